// A plastic-like material: a Lambertian base under a smooth dielectric coat (the layered model
// of Weidlich & Wilkie 2007 in the form renderers call "plastic"/"roughplastic"), isotropic or
// anisotropic GGX for the coat:
//   fr = F(wi·h)·D(h)·G2(wi, wo) / (4 cos θi cos θo)                         coat reflection
//      + (1 − F(cos θi))·(1 − F(cos θo))·ρ(λ) / (π η² (1 − ρ(λ)·F̄int))       base, through the coat
// F: dielectric Fresnel of the coat (index η = ior); F̄int: the coat's diffuse reflectance seen
// from inside (2∫ F(μ, 1/η) μ dμ), which sums the base–coat inter-reflections. Both terms are
// reciprocal; the albedo stays ≤ 1 because (1 − F̄ext) = η²(1 − F̄int). A sharp specular peak
// over a coloured diffuse base, with the Fresnel rise at grazing: the material class whose
// fits explode at grazing when the F–G split is left free (compress/fitter.h), for tests.
// Sampling: the coat's visible normals or cosine, mixed by the coat's Fresnel at wi.
#pragma once

#include "brdf/analytic/microfacet.h"
#include "brdf/analytic/coated_base.h"
#include "brdf/brdf.h"
#include "brdf/spectrum.h"

namespace facet {

class PlasticBrdf final : public Brdf {
 public:
  PlasticBrdf(float ior, float alpha_x, float alpha_y, SpectrumTable albedo, bool two_sided = false);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return two_sided_; }
  std::optional<float> ndf(const Vec3& h) const override { return dist_.D(h); }

 private:
  float coat_weight(const Vec3& wi) const;  ///< probability of sampling the coat lobe

  float ior_;
  MicrofacetDistribution dist_;
  SpectrumTable albedo_;
  bool two_sided_;
  CoatedBase base_;   ///< the base through the coat, and F̄int
};

}  // namespace facet
