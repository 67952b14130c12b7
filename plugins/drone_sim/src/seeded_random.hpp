#pragma once
// Uniform doubles from mt19937_64 with our own mapping (the top 53 bits of the engine, whose
// sequence the standard fixes; std::uniform_real_distribution's output it leaves open), so a
// seed gives the same forest and the same encounters with any standard library.
#include <random>

namespace mavplan::sim {

inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
inline double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

}  // namespace mavplan::sim
