// A Morpho-like structural-colour material: the iridescent blue of Morpho butterfly wing
// scales, as an analytic, reciprocal, energy-conserving spectral BRDF. It is the ground truth
// of the project's main scene, standing in for Dupuy & Jakob's measured Morpho wing.
//
// Physics (after Vukusic et al. 1999, "Quantified interference and diffraction in single
// Morpho butterfly scales", Proc. R. Soc. B 266; Kinoshita et al. 2002, "Mechanisms of
// structural colour in the Morpho butterfly", Proc. R. Soc. B 269):
//  - The scale carries parallel RIDGES running along the tangent x. Each ridge holds a stack
//    of thin chitin lamellae (n ≈ 1.56) separated by air: a multilayer reflector. Its
//    reflectance R(θ', λ) for the incidence angle θ' on the lamella is computed exactly by the
//    transfer-matrix method (multilayer.h), s and p averaged: `layers` chitin films of
//    `chitin_nm` separated by `air_nm` of air, on a chitin substrate. First-order Bragg peak
//    λ ≈ 2 (n dc cos θc + da cos θa): 480 nm at normal incidence for the defaults, moving
//    to shorter λ as θ' grows (the iridescence). The BRDF's mirror-direction peak sits a
//    little bluer (≈ 450 nm at 0°, ≈ 380 nm at 45°) because the lobe narrows toward the blue.
//  - The lamellae are tilted at random about the ridge axis and a little along it: their
//    normals h follow an anisotropic GGX distribution with roughness `alpha_x` (along the
//    ridges, narrow) and `alpha_y` (across, wide).
//  - DIFFRACTION: each lamella is only `lamella_width_nm` wide across the ridge, so the light
//    it reflects spreads by ≈ λ / width radians across the ridges, i.e. the half-vector
//    slopes by ≈ λ / (2·width). The across-ridge roughness grows with wavelength:
//        αy(λ) = sqrt(alpha_y² + (λ / (2·lamella_width_nm))²).
//  - RIDGE SHADOWING: neighbouring ridges (height/spacing = `ridge_ratio`) hide the lamellae
//    from directions that cross the ridges at a low elevation, but not from directions along
//    them: V(w) = cos θ / (cos θ + ridge_ratio·|w_y|) — it depends on the azimuth of w
//    relative to the ridges, not only on its elevation.
//  - Light the multilayer does not reflect reaches the dark, melanin-pigmented base, which
//    scatters diffusely with albedo ρb(λ) = base_albedo·exp((λ − 550 nm)/300 nm) (melanin
//    absorbs less toward the red), clamped to [0, 0.9].
//
// The BRDF, with Es(w, λ) = ∫ fs(w, wo, λ) cos θo dωo the layer's directional albedo:
//   fs(wi, wo, λ) = R(wi·h, λ) · D_λ(h) · G2_λ(wi, wo) · V(wi) · V(wo) / (4 cos θi cos θo)
//   fd(wi, wo, λ) = ρb(λ)/π · (1 − Es(wi, λ)) · (1 − Es(wo, λ))
//   fr = fs + fd.
// D_λ, G2_λ: GGX with (alpha_x, αy(λ)), height-correlated Smith. Reciprocal term by term.
// Energy: Es ≤ 1 (R ≤ 1, V ≤ 1, G2 ≤ G1), and the albedo is Es(wi) + ρb (1 − Es(wi))·
// ∫(1 − Es(wo)) cos θo/π dωo ≤ Es(wi) + ρb (1 − Es(wi)) ≤ 1. Es is tabulated once per
// parameter set (θ, φ folded by the model's symmetries, λ from 300 to 1100 nm every 10 nm)
// by stratified visible-normal quadrature, and interpolated.
//
// What the factored model ρd + ρs·D(θh,φh)·F(θd)·G(θi)·G(θo)/(cos θi cos θo) cannot
// represent exactly here, so that a fit has a realistic non-zero error: the lobe width that
// changes with λ (a shared D cannot; a per-λ fit can), the ridge shadowing V and the
// anisotropic Smith masking that depend on azimuth (G depends on elevation only), and the
// diffuse term (1 − Es(wi))(1 − Es(wo)) that varies with both directions (ρd is a constant).
//
// ndf() returns the λ-independent lamella-normal distribution, GGX (alpha_x, alpha_y) without
// the diffraction broadening — the dominant part of the lobe. sample() draws the lobe by GGX
// visible normals with αy(600 nm) with probability 0.8 and the cosine hemisphere otherwise.
//
// Parameters (ModelParams; make_model("morpho", {}) is the bundled material):
//   layers=6, chitin_nm=80, air_nm=115, n_chitin=1.56, alpha_x=0.08, alpha_y=0.25,
//   lamella_width_nm=1500, ridge_ratio=0.6, base_albedo=0.04, two_sided=0.
#pragma once

#include <memory>

#include "brdf/analytic/microfacet.h"
#include "brdf/analytic/multilayer.h"
#include "brdf/brdf.h"
#include "brdf/params.h"

namespace facet {

struct MorphoParams {
  int layers = 6;
  float chitin_nm = 80.f, air_nm = 115.f, n_chitin = 1.56f;
  float alpha_x = 0.08f, alpha_y = 0.25f;
  float lamella_width_nm = 1500.f;
  float ridge_ratio = 0.6f;
  float base_albedo = 0.04f;
  bool two_sided = false;
  /// Read (and validate) from named parameters; unset keys keep the defaults above.
  static MorphoParams from(const ModelParams& p);
};

class MorphoBrdf final : public Brdf {
 public:
  explicit MorphoBrdf(const MorphoParams& params = {});
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return params_.two_sided; }
  std::optional<float> ndf(const Vec3& h) const override { return ndf_.D(h); }

  /// Parts of the model, for tests and plots.
  double layer_reflectance(double cos_theta, double lambda_nm) const;
  float specular(const Vec3& wi, const Vec3& wo, float lambda) const;
  float layer_albedo(const Vec3& w, float lambda) const;  ///< Es(w, λ), interpolated
  float base_albedo(float lambda) const;
  float alpha_y_at(float lambda) const;
  const MorphoParams& params() const { return params_; }

  struct AlbedoTable;

 private:
  MorphoParams params_;
  ThinFilmStack stack_;
  MicrofacetDistribution ndf_, sampler_;
  std::shared_ptr<const AlbedoTable> albedo_;
};

}  // namespace facet
