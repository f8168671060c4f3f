// IEEE 754 binary16 ("half") conversion for the .fbrdf format's 16-bit precision, and the
// per-vector scaled quantisation it uses: a vector is stored as one f32 scale (its largest
// magnitude) and f16 values of v/scale ∈ [−1, 1] (relative step ≤ 2⁻¹¹ near the top, so
// ρs·D peaks of 1e5 or more never overflow f16's 65504).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace facet::compress {

inline uint16_t float_to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  uint32_t sign = (x >> 16) & 0x8000u;
  uint32_t mag = x & 0x7fffffffu;
  if (mag >= 0x7f800000u) return uint16_t(sign | (mag > 0x7f800000u ? 0x7e00u : 0x7c00u));
  if (mag >= 0x477ff000u) return uint16_t(sign | 0x7c00u);  // rounds to ≥ 65520: overflow
  if (mag < 0x38800000u) {                                  // subnormal or zero in half
    if (mag < 0x33000000u) return uint16_t(sign);
    uint32_t e = mag >> 23, m = (mag & 0x7fffffu) | 0x800000u;
    uint32_t shift = 126 - e;  // in [14, 24]
    // value = m·2^(e−150); half subnormal unit 2^−24, so h = m·2^(e−126) = m >> (126 − e)
    uint32_t h = m >> shift;
    uint32_t rem = m & ((1u << shift) - 1), halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (h & 1))) ++h;
    return uint16_t(sign | h);
  }
  uint32_t h = ((mag - 0x38000000u) >> 13);
  uint32_t rem = mag & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1))) ++h;
  return uint16_t(sign | h);
}

inline float half_to_float(uint16_t h) {
  uint32_t sign = uint32_t(h & 0x8000u) << 16;
  uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  float f;
  if (e == 0) {
    f = std::ldexp(float(m), -24);
    return sign ? -f : f;
  }
  uint32_t x = e == 31 ? (sign | 0x7f800000u | (m << 13)) : (sign | ((e + 112) << 23) | (m << 13));
  std::memcpy(&f, &x, 4);
  return f;
}

/// Largest magnitude of v (1 if v is all zero), the scale a vector is stored with.
inline float half_scale(const std::vector<float>& v) {
  float s = 0;
  for (float x : v) s = std::max(s, std::abs(x));
  return s > 0 ? s : 1.f;
}

/// v → what reading it back from f16 storage gives.
inline void quantise_half(std::vector<float>& v) {
  float s = half_scale(v);
  for (auto& x : v) x = half_to_float(float_to_half(x / s)) * s;
}

}  // namespace facet::compress
