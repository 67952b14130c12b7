// `mavplan generate boxes|forest`: seeded benchmark worlds as problem files.
#include "commands.hpp"
#include "validators.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/world_generator.hpp>

#include <fstream>
#include <iostream>
#include <memory>

namespace mavplan::cli {

namespace {

struct GenerateOptions {
  std::string out;  // empty: stdout
  BoxesOptions boxes;
  ForestOptions forest;
};

int write(const GeneratedProblem& p, const std::string& out) {
  if (out.empty()) {
    std::cout << p.yaml;
    return 0;
  }
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  if (!(file << p.yaml) || !file.flush()) throw ConfigError("--out: cannot write " + out);
  return 0;
}

// The options every generator has; `seed` is required so a world never depends on a default.
void addCommon(CLI::App* cmd, GenerateOptions& o, std::uint64_t& seed, int& count, double& robot_radius_m) {
  cmd->add_option("--seed", seed, "Random seed (the world is a pure function of it and the options)")
      ->required()
      ->check(kUnsigned);
  cmd->add_option("--out", o.out, "Write the problem YAML here (default: stdout)");
  cmd->add_option("--count", count, "Number of obstacles")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--robot-radius", robot_radius_m, "Robot sphere radius (m)")
      ->check(kPositive)
      ->capture_default_str();
}

}  // namespace

void addGenerateCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "Write a seeded random benchmark problem (boxes or forest)");
  // Not require_subcommand(): its message hides a misspelt generator name ("trees"), which
  // CLI11 then reports as an unexpected argument instead.
  cmd->require_subcommand(0, 1);
  cmd->callback([cmd] {
    if (cmd->get_subcommands().empty())
      throw CLI::ValidationError("generate",
                                 "name a generator: boxes or forest (see mavplan generate --help)");
  });

  CLI::App* boxes = cmd->add_subcommand(
      "boxes", "10 m cube of random axis-aligned boxes, the paper's Table 1 setting (sides in [min, max) m)");
  BoxesOptions& b = o->boxes;
  addCommon(boxes, *o, b.seed, b.count, b.robot_radius_m);
  boxes->add_option("--min-size", b.min_size_m, "Smallest box side (m), inclusive")
      ->check(kPositive)
      ->capture_default_str();
  boxes->add_option("--max-size", b.max_size_m, "Box sides are below this (m)")
      ->check(kPositive)
      ->capture_default_str();
  boxes->callback([o, &action] { action = [o] { return write(generateBoxes(o->boxes), o->out); }; });

  CLI::App* forest =
      cmd->add_subcommand("forest", "10 x 10 x 5 m forest of full-height vertical trunks with a minimum gap");
  ForestOptions& f = o->forest;
  addCommon(forest, *o, f.seed, f.count, f.robot_radius_m);
  forest->add_option("--min-radius", f.min_radius_m, "Smallest trunk radius (m), inclusive")
      ->check(kPositive)
      ->capture_default_str();
  forest->add_option("--max-radius", f.max_radius_m, "Largest trunk radius (m), inclusive")
      ->check(kPositive)
      ->capture_default_str();
  forest->add_option("--min-gap", f.min_gap_m, "Minimum distance between trunk surfaces (m)")
      ->check(kNonNegative)
      ->capture_default_str();
  forest->callback([o, &action] { action = [o] { return write(generateForest(o->forest), o->out); }; });
}

}  // namespace mavplan::cli
