// Mission files (mission.hpp): any text is a mission or a mavplan::Error. Nothing is flown.
#include "fuzz_common.hpp"

#include <mavplan/executive/mission.hpp>
#include <mavplan/plugin_loader.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto catalog = std::make_shared<const mavplan::PluginCatalog>();
  const std::string path = mavplan::fuzz::writeScratch("missions", "fuzzed.yaml", mavplan::fuzz::text(data, size));
  try {
    mavplan::executive::loadMission(path, catalog);
  } catch (const mavplan::Error&) {
  }
  return 0;
}
