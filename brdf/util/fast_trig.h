// Sine and cosine of a small angle, |a| ≤ π/4, by the minimax polynomials of Cephes' sinf and
// cosf (Moshier 1989, "Methods and Programs for Mathematical Functions"): within about one
// float ulp of the exact values, with no range reduction, table or branch. The samplers on a
// path's critical path use it where the angle is known to be small (the concentric disk's
// wedge angle, the offset of a point within an environment texel); libm's sincosf costs
// three to four times as much there.
#pragma once

namespace facet {

/// s = sin a, c = cos a for |a| ≤ π/4 (larger |a|: the error grows quickly).
inline void sincos_quarter(float a, float& s, float& c) {
  float a2 = a * a;
  s = a + a * a2 * (-1.6666654611e-1f + a2 * (8.3321608736e-3f + a2 * -1.9515295891e-4f));
  c = 1.f - 0.5f * a2 + a2 * a2 * (4.166664568298827e-2f + a2 * (-1.388731625493765e-3f + a2 * 2.443315711809948e-5f));
}

}  // namespace facet
