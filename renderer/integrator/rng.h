// Random numbers for the path tracer: PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast
// Space-Efficient Statistically Good Algorithms for Random Number Generation"), seeded per
// pixel and per sample from (scene seed, pixel index, sample index) through SplitMix64, so
// that every sample's numbers are fixed regardless of which thread draws them.
#pragma once

#include <cstdint>

#include "brdf/vec.h"

namespace facet::render {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Pcg32 {
 public:
  Pcg32(uint64_t seed, uint64_t stream) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next();
    state_ += seed;
    next();
  }
  /// The generator of sample `sample` of pixel `pixel` for the scene seed.
  static Pcg32 for_sample(uint64_t seed, uint64_t pixel, uint64_t sample) {
    uint64_t a = splitmix64(seed ^ splitmix64(pixel * 0x100000001B3ull + 0x51ED27ull));
    uint64_t b = splitmix64(a ^ (sample + 0x632BE59BD9B4E019ull));
    return Pcg32(b, splitmix64(b + pixel));
  }
  uint32_t next() {
    uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  /// Uniform in [0, 1): 24 random bits.
  float uniform() { return float(next() >> 8) * 0x1p-24f; }
  Vec2 uniform2() {
    float a = uniform();
    return {a, uniform()};
  }

 private:
  uint64_t state_, inc_;
};

}  // namespace facet::render
