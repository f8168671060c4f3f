// Lambertian (ideal diffuse) BRDF with a spectral albedo: fr = albedo(λ)/π, cosine-weighted
// sampling. One-sided by default.
#pragma once

#include "brdf/brdf.h"
#include "brdf/spectrum.h"

namespace facet {

class Lambertian final : public Brdf {
 public:
  explicit Lambertian(SpectrumTable albedo, bool two_sided = false);
  std::string describe() const override;
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return two_sided_; }

 private:
  SpectrumTable albedo_;
  bool two_sided_;
};

}  // namespace facet
