// The scene's `diffuse` material: Lambertian, fr = ρ(λ)/π with cosine-weighted sampling, where
// the reflectance ρ (any scene spectrum: constant, table, sRGB colour) is tabulated on a
// uniform 1 nm grid over [360, 830] nm (constant beyond) so that a lookup is O(1) — it is
// evaluated at every path vertex, twice, for four wavelengths.
#pragma once

#include <vector>

#include "brdf/brdf.h"
#include "renderer/spectrum/spectrum_curve.h"

namespace facet::render {

class DiffuseBrdf final : public Brdf {
 public:
  /// reflectance must lie in [0, 1] at every wavelength (facet::Error otherwise).
  DiffuseBrdf(const Spectrum& reflectance, bool two_sided);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  float eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> f) const override;
  BrdfSample sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda, std::span<float> f) const override;
  bool two_sided() const override { return two_sided_; }
  float reflectance(float lambda) const;

 private:
  std::vector<float> table_;  ///< ρ at 360, 361, ..., 830 nm
  bool two_sided_;
};

}  // namespace facet::render
