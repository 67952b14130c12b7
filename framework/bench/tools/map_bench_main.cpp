// mavplan_map_bench: the mapping benchmark as a standalone program.
//   mavplan_map_bench [config/bench/mapping.yaml] [out_dir]
// See framework/bench/mapping/mapping.hpp and docs/bench/mapping/README.md.
#include "../mapping/mapping.hpp"

#include <mavplan/errors.hpp>

#include <iostream>

int main(int argc, char** argv) {
  if (argc > 3 || (argc > 1 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))) {
    std::cerr
        << "usage: mavplan_map_bench [bench.yaml (default config/bench/mapping.yaml)] [out_dir (default "
           "bench_out/mapping)]\n";
    return 2;
  }
  const std::string yaml =
      argc > 1 ? argv[1] : std::string(MAVPLAN_SOURCE_DIR) + "/config/bench/mapping.yaml";
  const std::string out = argc > 2 ? argv[2] : "bench_out/mapping";
  try {
    return mavplan::bench::mapping::runMappingBench(yaml, out, std::cout);
  } catch (const std::exception& e) {
    std::cerr << "mavplan_map_bench: " << e.what() << '\n';
    return 1;
  }
}
