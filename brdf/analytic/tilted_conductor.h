// A rough conductor WITHOUT the period-π azimuthal symmetry: a sheared (sawtooth, blazed)
// finish whose facets lean toward +x, so that fr(φ) ≠ fr(φ + π) (the defaults: wi at 30° on
// the +x side into the normal reads 122x the same pair rotated by π). A stand-in for measured
// anisotropic materials that a φi reduction of 2 or 4 (rgl/acquisition.h) would get wrong.
//
// Microsurface: a height field in the sense of Heitz 2014 ("Understanding the
// Masking-Shadowing Function in Microfacet-Based BRDFs"), whose normals' mean is z:
//  - facets: D_f(h) = c · D_ggx(R h) on h.z > 0, where R turns the mean facet normal
//    t = (sin τ, 0, cos τ) (τ = tilt_deg) onto z and D_ggx is the GGX NDF of microfacet.h; c
//    renormalises for the part of the tilted lobe that falls below the horizon (a thin lune on
//    the +x side), so that ∫ D_f(h) cos θh dωh = 1;
//  - risers: vertical walls facing −x with the area m_x = ∫ D_f(h) h.x dωh that makes the
//    microsurface's mean normal z (∫ D h dωh = ẑ, a height field's condition). They reflect
//    nothing (as if dark), but they mask.
// Smith masking for that D: Heitz 2014's projected-area normalisation solved for a G1
// that does not depend on the facet (Smith's assumption):
//   G1(w) = cos θ / Σ(w),   Σ(w) = ∫ D_f(h) max(0, w·h) dωh + m_x · max(0, −w.x) ≥ cos θ,
// with the facets' integral written as the tilted GGX's projected area (cos θ'(1 + Λ(w')), or
// |cos θ'| Λ(w') below the tilted horizon; w' = R w) less the lune's part (tabulated over w).
//   fr = F(wi·h, λ) · D_f(h) · G1(wi) G1(wo) / (4 cos θi cos θo) = F · D_f(h) / (4 Σ(wi) Σ(wo))
// F: the conductor (or perfect-mirror) Fresnel of microfacet_brdf.h. fr is reciprocal (a
// function of h, wi·h and the symmetric product Σ(wi)Σ(wo)), non-negative, finite at the
// horizon (Σ > 0), and its albedo is ≤ 1: G1(wo) ≤ 1 and ∫ D_f G1(wi) max(0, wi·h) dωh ≤ cos θi.
// Sampling: the GGX visible normals of R wi in the tilted frame (Heitz 2018), turned back by
// Rᵀ; for wi behind the tilted horizon, D_ggx·cos in the tilted frame. Half vectors below
// the macro horizon are failed samples; pdf() is the density of the branch wi selects.
#pragma once

#include <vector>

#include "brdf/analytic/microfacet.h"
#include "brdf/analytic/microfacet_brdf.h"
#include "brdf/brdf.h"

namespace facet {

class TiltedConductorBrdf final : public Brdf {
 public:
  /// tilt_deg in [0, 45]: the facets' mean normal leans from z toward +x by this angle.
  TiltedConductorBrdf(float alpha_x, float alpha_y, float tilt_deg, FresnelSpec fresnel, bool two_sided = false);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return two_sided_; }
  std::optional<float> ndf(const Vec3& h) const override { return D(h); }

  /// The facets' NDF D_f(h) (0 for h.z ≤ 0); ∫ D_f cos θh dωh = 1.
  float D(const Vec3& h) const;
  /// Σ(w) = cos θ / G1(w): the projected area of facets and risers toward w (w.z ≥ 0).
  float projected_area(const Vec3& w) const;
  /// m_x: the risers' area per unit macro area.
  float riser_area() const { return float(riser_); }

 private:
  Vec3 to_tilted(const Vec3& w) const { return {ct_ * w.x - st_ * w.z, w.y, st_ * w.x + ct_ * w.z}; }
  Vec3 from_tilted(const Vec3& w) const { return {ct_ * w.x + st_ * w.z, w.y, -st_ * w.x + ct_ * w.z}; }
  /// ∫ over the lune (h.z ≤ 0 < (R h).z) of D_ggx(R h) max(0, w·h) dωh, from the table.
  float lune_area(const Vec3& w) const;

  MicrofacetDistribution dist_;  ///< the untilted GGX, in the tilted frame
  FresnelSpec fresnel_;
  float tilt_deg_, st_, ct_;
  bool two_sided_;
  double norm_ = 1;   ///< c
  double riser_ = 0;  ///< m_x
  static constexpr int kLuneTheta = 48, kLunePhi = 96;  ///< table nodes over θ ∈ [0, π/2], φ ∈ [−π, π]
  std::vector<float> lune_;                              ///< [φ][θ]
};

}  // namespace facet
