// Standard sampling routines shared by the analytic models and the renderer: warps of the unit
// square to the disk and hemisphere with their densities, and the balance/power heuristics.
#pragma once

#include "brdf/vec.h"

namespace facet {

/// Shirley–Chiu concentric map of [0,1)² to the unit disk.
Vec2 sample_concentric_disk(Vec2 u);
/// Cosine-weighted hemisphere around +z; pdf = cos θ / π.
Vec3 sample_cosine_hemisphere(Vec2 u);
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0 ? cos_theta * kInvPi : 0.f; }
/// Uniform sphere; pdf = 1 / 4π.
Vec3 sample_uniform_sphere(Vec2 u);
constexpr float kUniformSpherePdf = 0.25f * kInvPi;
/// Uniform hemisphere around +z; pdf = 1 / 2π.
Vec3 sample_uniform_hemisphere(Vec2 u);
constexpr float kUniformHemispherePdf = 0.5f * kInvPi;

/// Multiple importance sampling weights for strategy f against g (Veach 1997).
inline float power_heuristic(float pdf_f, float pdf_g) {
  float f = pdf_f * pdf_f, g = pdf_g * pdf_g;
  return f + g > 0 ? f / (f + g) : 0.f;
}
inline float balance_heuristic(float pdf_f, float pdf_g) {
  return pdf_f + pdf_g > 0 ? pdf_f / (pdf_f + pdf_g) : 0.f;
}

}  // namespace facet
