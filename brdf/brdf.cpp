// Default implementations of the BRDF interface (see brdf.h).
#include "brdf/brdf.h"

namespace facet {

void Brdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  eval(wi, wo, bands(), out);
}

float Brdf::eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> f) const {
  eval(wi, wo, lambda, f);
  return pdf(wi, wo);
}

BrdfSample Brdf::sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda, std::span<float> f) const {
  BrdfSample s = sample(wi, u);
  if (s.pdf > 0) eval(wi, s.wo, lambda, f);
  return s;
}

float eval_at(const Brdf& brdf, const Vec3& wi, const Vec3& wo, float lambda) {
  float out = 0;
  brdf.eval(wi, wo, std::span<const float>(&lambda, 1), std::span<float>(&out, 1));
  return out;
}

}  // namespace facet
