// Lambertian BRDF (see lambertian.h).
#include "brdf/analytic/lambertian.h"

#include "brdf/sampling.h"
#include "brdf/util/error.h"

namespace facet {

Lambertian::Lambertian(SpectrumTable albedo, bool two_sided)
    : albedo_(std::move(albedo)), two_sided_(two_sided) {
  for (float v : albedo_.values())
    if (!(v >= 0.f && v <= 1.f)) fail("lambertian: albedo must lie in [0, 1], got ", v);
}

std::string Lambertian::describe() const {
  return str("Lambertian, albedo ", albedo_.values().front(), "..", albedo_.values().back());
}

void Lambertian::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                      std::span<float> out) const {
  bool above = wi.z > 0 && wo.z > 0;
  for (size_t k = 0; k < lambda.size(); ++k) out[k] = above ? albedo_(lambda[k]) * kInvPi : 0.f;
}

BrdfSample Lambertian::sample(const Vec3& wi, Vec2 u) const {
  if (wi.z <= 0) return {};
  Vec3 wo = sample_cosine_hemisphere(u);
  return {wo, cosine_hemisphere_pdf(wo.z)};
}

float Lambertian::pdf(const Vec3& wi, const Vec3& wo) const {
  return wi.z > 0 ? cosine_hemisphere_pdf(wo.z) : 0.f;
}

}  // namespace facet
