// Square-to-disk/hemisphere/sphere warps (see sampling.h).
#include "brdf/sampling.h"

#include "brdf/util/fast_trig.h"

namespace facet {

Vec2 sample_concentric_disk(Vec2 u) {
  // Shirley–Chiu: the square's point (ox, oy) lies in the wedge of its larger coordinate, at
  // the angle a = π/4 · (smaller / larger) ∈ [−π/4, π/4] from the wedge's axis (the y wedge's
  // angle is π/2 − a: sine and cosine swap). Both wedges are handled by selection rather than
  // a branch (the comparison is a coin flip), and |a| ≤ π/4 needs no range reduction.
  float ox = 2.f * u.x - 1.f, oy = 2.f * u.y - 1.f;
  bool x_wedge = std::abs(ox) > std::abs(oy);
  float r = x_wedge ? ox : oy;
  float num = x_wedge ? oy : ox;
  float a = r != 0.f ? 0.25f * kPi * (num / r) : 0.f;
  float s, c;
  sincos_quarter(a, s, c);
  return x_wedge ? Vec2{r * c, r * s} : Vec2{r * s, r * c};
}

Vec3 sample_cosine_hemisphere(Vec2 u) {
  Vec2 d = sample_concentric_disk(u);
  float z = std::sqrt(std::max(0.f, 1.f - d.x * d.x - d.y * d.y));
  return {d.x, d.y, z};
}

Vec3 sample_uniform_sphere(Vec2 u) {
  float z = 1.f - 2.f * u.x;
  float r = std::sqrt(std::max(0.f, 1.f - z * z));
  float phi = 2.f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3 sample_uniform_hemisphere(Vec2 u) {
  float z = u.x;
  float r = std::sqrt(std::max(0.f, 1.f - z * z));
  float phi = 2.f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace facet
