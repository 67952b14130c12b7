#pragma once
// Seeded Gaussian noise with our own Box-Muller transform: std::normal_distribution's output
// is left to the library, our mapping is not, so a seed gives the same noise everywhere.
#include <cmath>
#include <cstdint>
#include <random>

namespace mavplan::sim {

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  // A standard normal draw.
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1] so the log is finite.
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * 3.14159265358979323846 * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  double next(double stddev) { return stddev > 0.0 ? stddev * next() : 0.0; }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mavplan::sim
