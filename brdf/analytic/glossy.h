// A stand-in for measured glossy dielectrics (white paints, phenolics, acrylics): a GGX
// dielectric specular lobe over a Lambertian base seen through the coat (the layered form of
// plastic.h, Weidlich & Wilkie 2007), whose roughness FALLS TOWARD GRAZING, the trend of
// Beckmann–Kirchhoff and Harvey–Shack scattering theory (Beckmann & Spizzichino 1963; Harvey
// et al. 2007): there the surface enters through its phase roughness σ·cos θ, so a rough
// surface looks smoother, its specular spike taller and narrower, the more grazing the light.
// Here that is written phenomenologically into the microfacet lobe's width:
//   α(θd) = α0 · (cos θd)^q,   cos θd = wi·h = wo·h   (h = the half vector)
//   fr = F(cos θd)·D_α(θd)(h)·G2_α(θd)(wi, wo) / (4 cos θi cos θo)                coat reflection
//      + (1 − F(cos θi))·(1 − F(cos θo))·ρ(λ) / (π η² (1 − ρ(λ)·F̄int))             base, through the coat
// θd is symmetric in wi and wo, so fr is reciprocal, and for each θd the lobe is a GGX lobe
// normalised in h (∫ D_α cos θh dωh = 1). At the mirror direction θd = θi, so with q > 0 the
// peak grows with θi much faster than by the Fresnel rise and the 1/cos² of the projected
// solid angle alone, and its width in θh shrinks by (cos θi)^q (tests/brdf/test_standins.cpp
// measures both). q = 0 is plastic.h's model (where N below is 1); q = 1 scales the slope
// roughness like the phase roughness. The defaults (α0 = 0.05, q = 0.5) from θi = 0 to 85°:
// the peak fr(wi, mirror(wi)) grows 1.97·10⁴-fold (1.47 → 2.9·10⁴ sr⁻¹), its half-width in θh
// narrows 3.9x across the plane of incidence (0.037 → 0.0095 rad) and 5.0x within it.
// F: dielectric Fresnel (η = ior); F̄int = 2∫ F(μ, 1/η) μ dμ sums the inter-reflections under
// the coat: the base alone reflects exactly (1 − F(cos θi))·ρ of the light.
// Energy: at a fixed wi, θd varies across the lobe, and toward grazing the lobe's side that
// leans toward the normal (larger cos θd) has the larger α: its tails are those of a rougher
// lobe, so the coat alone can reflect more than F(cos θi) (measured: 38 % more at 89.9° for
// the defaults, 90 % for α0 = 0.3, q = 1). The coat is therefore divided by N(cos θi)·N(cos θo),
// N ≥ 1 tabulated at construction (128 values of cos θ, dense at grazing) so that the coat's
// albedo is ≤ F(cos θi)/(1 + m) at every node: the albedo as a sum over a quadrature
// (importance-sampled, stratified) with N in place, solved for N by symmetric scaling and then
// raised to hold outright; m (0.3 %, 1.8 % near grazing) covers the quadrature's error. The
// whole albedo is then ≤ F + (1 − F)·ρ ≤ 1, and the product keeps fr reciprocal. N = 1 (the
// lobe as written) wherever the coat stays within F/(1 + m); for the defaults: N = 1 up to 10°
// and from 65° to 86°, at most 1.005 in between (around 45°, where the Fresnel's curvature
// across the lobe adds 0.4 %), 1.018 at 88°, 1.056 at 89°. Below cos θ = 1e-5 (the last
// 0.0006°) N is held at its last value. Checked against an independent quadrature over half
// vectors (eval() only), α0 from 0.001 to 1, q from 0 to 4, θi up to 89.95°: the coat's albedo
// is ≤ 0.9971·F, and ≥ 0.94·F wherever the raw lobe had an excess (defaults).
// Sampling: GGX visible normals with the roughness of the mirror configuration α(θi), or the
// cosine, mixed by the coat's Fresnel at wi; pdf() is exactly that mixture.
// No ndf(): virtual acquisition (rgl/acquisition.h) extracts the NDF from retro-reflection
// by power iteration, as the RGL pipeline does for a measured sample (Dupuy et al. 2015). The
// diffuse base gives that NDF a floor, so the file's warped grid also covers the directions
// away from the peak; the coat's D alone would leave the base unmeasured there (at the small
// preset, fr off the peak read back at ~1 % of its value).
#pragma once

#include <utility>
#include <vector>

#include "brdf/analytic/microfacet.h"
#include "brdf/analytic/coated_base.h"
#include "brdf/brdf.h"
#include "brdf/spectrum.h"

namespace facet {

class GlossyBrdf final : public Brdf {
 public:
  /// alpha: α0 at normal incidence; narrowing_exp: q ≥ 0.
  GlossyBrdf(float ior, float alpha, float narrowing_exp, SpectrumTable albedo, bool two_sided = false);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return two_sided_; }

  /// α(θd) = α0·(cos θd)^q, at least 1e-4 (the distribution's own floor).
  float alpha_at(float cos_theta_d) const;
  /// N(cos θ) ≥ 1, the coat's energy normalisation (interpolated from its table).
  float coat_norm(float cos_theta) const;

 private:
  float coat_weight(const Vec3& wi) const;  ///< probability of sampling the coat lobe
  /// The coat's fr before the normalisation: F·D·G2/(4 cos θi cos θo), same for every λ.
  double coat_raw(const Vec3& wi, const Vec3& wo) const;
  /// Its directional albedo at cos θi = c as a quadrature: (cos θo, weight) of each point.
  std::vector<std::pair<float, float>> coat_samples(float c, int n) const;

  float ior_, alpha0_, q_;
  SpectrumTable albedo_;
  bool two_sided_;
  CoatedBase base_;   ///< the base through the coat, and F̄int
  static constexpr int kNormNodes = 128;  ///< N at cos θ = (j / 127)² (dense at grazing)
  std::vector<float> norm_;
};

}  // namespace facet
