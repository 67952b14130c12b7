// Planning bench files (bench/planning/planning.hpp): any text is a bench or a mavplan::Error.
#include "fuzz_common.hpp"

#include <mavplan/plugin_loader.hpp>

#include "planning/planning.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Holds every plugin library open: a registry's own handles are closed when it goes, and
  // libFuzzer would then read the unmapped library's coverage counters.
  static const mavplan::PluginCatalog keep_plugins_loaded;
  const std::string path =
      mavplan::fuzz::writeScratch("bench", "fuzzed.yaml", mavplan::fuzz::text(data, size));
  try {
    const mavplan::bench::planning::BenchSpec spec = mavplan::bench::planning::loadBenchSpec(path, {}, true);
    mavplan::bench::planning::makeRunList(spec);
  } catch (const mavplan::Error&) {
  }
  return 0;
}
