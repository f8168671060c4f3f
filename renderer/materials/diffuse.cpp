// Diffuse material (see diffuse.h).
#include "renderer/materials/diffuse.h"

#include <algorithm>

#include "brdf/sampling.h"
#include "brdf/util/error.h"

namespace facet::render {

DiffuseBrdf::DiffuseBrdf(const Spectrum& reflectance, bool two_sided) : two_sided_(two_sided) {
  table_.resize(471);
  for (int i = 0; i < 471; ++i) {
    float v = reflectance(360.f + i);
    if (!(v >= 0.f && v <= 1.f + 1e-6f)) fail("diffuse: reflectance must lie in [0, 1], got ", v, " at ", 360 + i, " nm");
    table_[i] = std::min(v, 1.f);
  }
}

std::string DiffuseBrdf::describe() const {
  auto [lo, hi] = std::minmax_element(table_.begin(), table_.end());
  return str("diffuse, reflectance ", *lo, "..", *hi, two_sided_ ? ", two-sided" : "");
}

float DiffuseBrdf::reflectance(float lambda) const {
  float x = std::clamp(lambda - 360.f, 0.f, 469.9999f);
  if (!(x == x)) return 0.f;
  int i = int(x);
  float t = x - float(i);
  return (1 - t) * table_[i] + t * table_[i + 1];
}

void DiffuseBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> out) const {
  bool above = wi.z > 0 && wo.z > 0;
  for (size_t k = 0; k < lambda.size(); ++k) out[k] = above ? reflectance(lambda[k]) * kInvPi : 0.f;
}

BrdfSample DiffuseBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (wi.z <= 0) return {};
  Vec3 wo = sample_cosine_hemisphere(u);
  return {wo, cosine_hemisphere_pdf(wo.z)};
}

float DiffuseBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  return wi.z > 0 ? cosine_hemisphere_pdf(wo.z) : 0.f;
}

float DiffuseBrdf::eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                            std::span<float> f) const {
  DiffuseBrdf::eval(wi, wo, lambda, f);
  return DiffuseBrdf::pdf(wi, wo);
}

BrdfSample DiffuseBrdf::sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda,
                                    std::span<float> f) const {
  BrdfSample s = DiffuseBrdf::sample(wi, u);
  if (s.pdf > 0) DiffuseBrdf::eval(wi, s.wo, lambda, f);
  return s;
}

}  // namespace facet::render
