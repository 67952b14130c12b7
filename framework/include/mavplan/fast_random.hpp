#pragma once
// A small, fast random stream for samplers' inner loops (SplitMix64, Steele, Lea and Flood
// 2014). OMPL's RNG costs about 20 ns a uniform number here (libstdc++'s generate_canonical over
// mt19937) and more for a Gaussian; this costs about 2 ns. Seed it from the sampler's own
// ompl::RNG (StateSampler::rng_), so OMPL's seed still fixes every run.
#include <mavplan/geometry.hpp>

#include <cstdint>

namespace mavplan {

class FastRandom {
 public:
  explicit FastRandom(std::uint64_t seed) : state_(seed) {}
  // Seeded with 62 bits from an ompl::RNG (anything with uniformInt(int, int)).
  template <class OmplRng>
  static FastRandom seededFrom(OmplRng& rng) {
    const auto draw = [&rng] { return static_cast<std::uint64_t>(rng.uniformInt(0, 0x7fffffff)); };
    const std::uint64_t high = draw();
    return FastRandom((high << 31) ^ draw());
  }

  // Uniform in [0, 1) and in [-1, 1), 53 bits.
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniformSigned() { return static_cast<double>(next() >> 11) * 0x1.0p-52 - 1.0; }

  // Uniform in the closed unit ball, by rejection from its cube: on average 6/π ≈ 1.9 draws of
  // three numbers, cheaper than a Gaussian direction and a cube-root radius, with the same
  // distribution. Bounded: after 64 misses in a row (p ≈ 1e-20) the centre.
  Vec3 inUnitBall() {
    for (int draw = 0; draw < 64; ++draw) {
      const Vec3 u(uniformSigned(), uniformSigned(), uniformSigned());
      if (u.squaredNorm() <= 1.0) return u;
    }
    return Vec3::Zero();
  }

 private:
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

}  // namespace mavplan
