// Float trigonometry for the hot paths, by the minimax polynomials of Cephes (Moshier 1989,
// "Methods and Programs for Mathematical Functions"), within a few float ulps of the exact
// values and without libm's calls, tables or branches:
//   - sincos_quarter: sine and cosine of a small angle, |a| ≤ π/4 (no range reduction). The
//     samplers use it where the angle is known to be small (the concentric disk's wedge angle,
//     the offset of a point within an environment texel); libm's sincosf costs three to four
//     times as much there.
//   - atan2_poly, asin01_poly: Cephes' atanf and asinf reductions, with their fix-ups as
//     selects (for random directions each is a coin flip that a branch mispredicts). The
//     factored model's lookup takes four asin and three atan2 per evaluation; libm's took a
//     third of the lookup's time.
#pragma once

#include <algorithm>
#include <cmath>

namespace facet {

/// s = sin a, c = cos a for |a| ≤ π/4 (larger |a|: the error grows quickly).
inline void sincos_quarter(float a, float& s, float& c) {
  float a2 = a * a;
  s = a + a * a2 * (-1.6666654611e-1f + a2 * (8.3321608736e-3f + a2 * -1.9515295891e-4f));
  c = 1.f - 0.5f * a2 + a2 * a2 * (4.166664568298827e-2f + a2 * (-1.388731625493765e-3f + a2 * 2.443315711809948e-5f));
}

/// atan2(y, x) ∈ [−π, π] for finite y, x (NaN in, NaN out), within 2 float ulps of the
/// result plus 1e-7 rad. atan2(±0, ±0) = ±0 (libm: ±π for x = −0).
inline float atan2_poly(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  float t = lo / std::max(hi, 1e-30f);  // tan of the angle folded into [0, π/4]
  // Cephes atanf: beyond tan(π/8), atan t = π/4 + atan((t − 1) / (t + 1)).
  const bool big = t > 0.41421356237f;
  const float r = big ? (t - 1.f) / (t + 1.f) : t;
  const float z = r * r;
  float a = ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z) * r + r;
  a += big ? 0.78539816340f : 0.f;
  a = ay > ax ? 1.57079632679f - a : a;
  a = x < 0 ? 3.14159265359f - a : a;
  return std::copysign(a, y) + ((x - x) + (y - y));  // + 0, or NaN for a NaN input
}

/// asin(x) for x ∈ [0, 1] (clamped there; NaN in, NaN out), within 2 float ulps plus 1e-7 rad.
inline float asin01_poly(float x) {
  x = std::min(x, 1.f);
  // Cephes asinf: beyond 1/2, asin x = π/2 − 2 asin(√((1 − x)/2)).
  const bool big = x > 0.5f;
  const float z = big ? 0.5f * (1.f - x) : x * x;
  const float s = big ? std::sqrt(z) : x;
  const float p = ((((4.2163199048e-2f * z + 2.4181311049e-2f) * z + 4.5470025998e-2f) * z + 7.4953002686e-2f) * z +
                   1.6666752422e-1f) * z * s + s;
  return big ? 1.57079632679f - 2.f * p : p;
}

}  // namespace facet
