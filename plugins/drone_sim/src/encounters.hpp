#pragma once
// Seeded encounters: movers placed to meet the vehicle on its route (a world file's
// `encounters:`, plugins/drone_sim/README.md). One description and a seed give the movers:
// each seed draws the meeting point, speeds, timing, headings and offsets from the ranges.
#include <mavplan/config.hpp>
#include <mavplan/sim/world.hpp>

#include <cstdint>

namespace mavplan::sim {

// Adds the movers (and, for `occluded`, the occluding trunk) of one `encounters:` entry to `w`.
// `seed` is the entry's own stream. ConfigError with file:line:col on a bad entry.
void expandEncounter(const ConfigNode& node, std::uint64_t seed, World& w);

}  // namespace mavplan::sim
