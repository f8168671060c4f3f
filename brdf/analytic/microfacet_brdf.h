// Rough-surface reflection: the single-scattering microfacet BRDF of Cook & Torrance / Walter
// et al. 2007 with anisotropic GGX or Beckmann normals and height-correlated Smith G2:
//     fr(wi, wo, λ) = F(wi·h, λ) · D(h) · G2(wi, wo) / (4 cos θi cos θo),   h = (wi+wo)/|wi+wo|.
// Two Fresnel terms:
//  - conductor: exact unpolarised Fresnel of a complex index n(λ) + i·k(λ) (tabulated metals,
//    constants, or a perfect mirror F = 1 for white-furnace tests);
//  - dielectric: exact Fresnel of a real index n(λ) = A + B/λ² (Cauchy; λ in µm). This is
//    the REFLECTION-ONLY part of a rough dielectric interface: the transmitted energy leaves
//    the model (as if absorbed below), so the albedo is the reflected fraction only.
// Single scattering loses the energy of inter-reflections between microfacets, so the albedo
// is below F even for F = 1 (about 1 − albedo is lost at α = 1; see the tests).
// Sampling: visible normals (GGX, Heitz 2018) or D·cos (Beckmann), reflected about h.
#pragma once

#include <string>

#include "brdf/analytic/metal_ior.h"
#include "brdf/analytic/microfacet.h"
#include "brdf/brdf.h"

namespace facet {

/// Fresnel reflectance as a function of cos θ (on the microfacet) and λ.
struct FresnelSpec {
  enum class Kind { Conductor, Perfect, Dielectric } kind = Kind::Perfect;
  ComplexIor conductor;           ///< Kind::Conductor
  float cauchy_a = 1.5f;          ///< Kind::Dielectric: n(λ) = a + b / (λ/µm)²
  float cauchy_b = 0.f;
  std::string name;               ///< for describe(): "gold", "eta=0.2,k=3", "ior=1.5"
  float reflectance(float cos_theta, float lambda_nm) const;
};

class MicrofacetBrdf final : public Brdf {
 public:
  MicrofacetBrdf(NdfKind kind, float alpha_x, float alpha_y, FresnelSpec fresnel,
                 bool two_sided = false);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return two_sided_; }
  std::optional<float> ndf(const Vec3& h) const override { return dist_.D(h); }

  const MicrofacetDistribution& distribution() const { return dist_; }

 private:
  MicrofacetDistribution dist_;
  FresnelSpec fresnel_;
  bool two_sided_;
};

}  // namespace facet
