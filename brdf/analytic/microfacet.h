// Anisotropic microfacet normal distributions (GGX / Trowbridge–Reitz and Beckmann) with
// height-correlated Smith masking-shadowing, after Heitz 2014 ("Understanding the
// Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2)), and their samplers:
// GGX visible normals after Heitz 2018 ("Sampling the GGX Distribution of Visible Normals",
// JCGT 7(4)); Beckmann by sampling D(h)·cos θh exactly (its slope distribution is a Gaussian).
//
// Local frame: z = macro normal, x = tangent, αx along x. Everything is written so that no
// division by a cosine appears unguarded: Λ is carried multiplied by cos θ ("cosΛ"), which is
// finite at the horizon, so G2/(cos θi cos θo) and G1/cos θi stay finite for every direction.
#pragma once

#include "brdf/vec.h"

namespace facet {

enum class NdfKind { Ggx, Beckmann };

class MicrofacetDistribution {
 public:
  /// Roughness is clamped to [1e-4, 4]; the models accept α in [0.001, 1] and more.
  MicrofacetDistribution(NdfKind kind, float alpha_x, float alpha_y);

  NdfKind kind() const { return kind_; }
  float alpha_x() const { return ax_; }
  float alpha_y() const { return ay_; }

  /// D(h) for a unit h with h.z > 0 (0 otherwise); ∫ D(h) cos θh dωh = 1.
  float D(const Vec3& h) const;
  /// cos θ · Λ(w) (Smith's Λ times the cosine), ≥ 0, finite at the horizon.
  float cos_lambda(const Vec3& w) const;
  /// G1(w) = 1/(1 + Λ(w)).
  float G1(const Vec3& w) const;
  /// Height-correlated G2(wi, wo)/(cos θi · cos θo) = 1/(cos θi cos θo (1 + Λi + Λo)).
  float G2_over_cos(const Vec3& wi, const Vec3& wo) const;

  /// Sample a microfacet normal for the viewing direction wi (wi.z > 0): visible normals
  /// (GGX) or D·cos (Beckmann).
  Vec3 sample_h(const Vec3& wi, Vec2 u) const;
  /// Solid-angle density of the wo = reflect(wi, h) that sample_h + reflection produces.
  float reflect_pdf(const Vec3& wi, const Vec3& wo, const Vec3& h) const;

 private:
  NdfKind kind_;
  float ax_, ay_;
};

}  // namespace facet
