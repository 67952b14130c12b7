// `mavplan generate boxes|forest`: seeded benchmark worlds as problem files.
#include "commands.hpp"
#include "validators.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/voxel_export.hpp>
#include <mavplan/world_generator.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

namespace mavplan::cli {

namespace {

struct GenerateOptions {
  std::string out;                // empty: stdout
  std::string format = "yaml";    // yaml: primitives inline; bt: voxels in OUT.bt beside OUT
  std::vector<double> robot_box;  // empty: the generator's sphere
  BoxesOptions boxes;
  ForestOptions forest;
};

void writeText(const std::string& text, const std::string& out) {
  if (out.empty()) {
    std::cout << text;
    return;
  }
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  if (!(file << text) || !file.flush()) throw ConfigError("--out: cannot write " + out);
}

int write(const GeneratedProblem& p, const GenerateOptions& o) {
  if (o.format == "yaml" && o.robot_box.empty()) {
    writeText(p.yaml, o.out);
    return 0;
  }
  // Voxels (and a box robot) go through the voxel export: two files, so --out is needed.
  if (o.format != "bt") throw ConfigError("--robot-box needs --format bt (the voxel export)");
  if (o.out.empty()) throw ConfigError("--format bt writes two files (OUT and OUT.bt): give --out");
  namespace fs = std::filesystem;
  const fs::path yaml(o.out), bt = fs::path(o.out).replace_extension(".bt");
  std::optional<Vec3> box;
  std::string command =
      (p.command.empty() ? std::string("mavplan generate ") + p.generator : p.command) + " --format bt";
  if (!o.robot_box.empty()) {
    box = Vec3(o.robot_box[0], o.robot_box[1], o.robot_box[2]);
    std::ostringstream b;
    b << " --robot-box " << o.robot_box[0] << " " << o.robot_box[1] << " " << o.robot_box[2];
    command += b.str();
  }
  command += " --out " + yaml.filename().string();
  const VoxelProblem v = exportVoxelProblem(p, box, bt.string(), bt.filename().string(), command);
  writeText(v.yaml, o.out);
  std::cerr << "wrote " << o.out << " and " << bt.string() << " (" << v.occupied_voxels
            << " occupied voxels)\n";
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
  cmd->add_option(
         "--format", o.format,
         "yaml: the primitives inline; bt: rasterised into an OctoMap OUT.bt beside OUT (needs --out)")
      ->check(CLI::IsMember({"yaml", "bt"}))
      ->capture_default_str();
  cmd->add_option("--robot-box", o.robot_box,
                  "With --format bt: the robot as an axis-aligned box of these edge lengths (m), X Y Z")
      ->expected(3)
      ->check(kPositive);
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
  boxes->callback([o, &action] { action = [o] { return write(generateBoxes(o->boxes), *o); }; });

  CLI::App* forest = cmd->add_subcommand(
      "forest",
      "Forest of full-height vertical trunks with a minimum gap (10 x 10 x 5 m; --length stretches x)");
  ForestOptions& f = o->forest;
  forest
      ->add_option_function<double>(
          "--length",
          [&f](double length) {
            const ForestOptions stretched = forestOfLength(length);
            f.bounds = stretched.bounds;
            f.trunk_x_max_m = stretched.trunk_x_max_m;
            f.goal = stretched.goal;
          },
          "Forest length along x (m, >= 4; default 10): bounds, trunk band and goal stretch with it")
      ->check(CLI::Range(4.0, 10000.0));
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
  forest->callback([o, &action] { action = [o] { return write(generateForest(o->forest), *o); }; });
}

}  // namespace mavplan::cli
