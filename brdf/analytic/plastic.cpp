// The plastic-like layered BRDF (see plastic.h).
#include "brdf/analytic/plastic.h"

#include <algorithm>
#include <cmath>

#include "brdf/analytic/fresnel.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"

namespace facet {

PlasticBrdf::PlasticBrdf(float ior, float alpha_x, float alpha_y, SpectrumTable albedo, bool two_sided)
    : ior_(ior), dist_(NdfKind::Ggx, alpha_x, alpha_y), albedo_(std::move(albedo)), two_sided_(two_sided), base_(ior) {
  if (!(ior > 1 && ior < 4)) fail("plastic: ior must lie in (1, 4), got ", ior);
  if (!(alpha_x > 0 && alpha_y > 0 && std::isfinite(alpha_x) && std::isfinite(alpha_y)))
    fail("plastic: roughness must be positive and finite, got ", alpha_x, ", ", alpha_y);
  for (float a : albedo_.values())
    if (!(a >= 0 && a <= 1)) fail("plastic: albedo must lie in [0, 1], got ", a);
}

std::string PlasticBrdf::describe() const {
  return str("plastic: Lambertian base under a GGX dielectric coat, ior=", ior_, ", alpha_x=", dist_.alpha_x(),
             " alpha_y=", dist_.alpha_y());
}

void PlasticBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                       std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.f);
  if (!(wi.z > 0 && wo.z > 0)) return;
  Vec3 h = normalize(wi + wo);
  double coat = 0.25 * double(dist_.D(h)) * dist_.G2_over_cos(wi, wo) * fresnel_dielectric(dot(wi, h), ior_);
  const double through = base_.through(wi, wo);
  if (!std::isfinite(coat)) coat = 0;
  for (size_t k = 0; k < lambda.size(); ++k) {
    double rho = albedo_(lambda[k]);
    out[k] = float(coat + through * base_.albedo_factor(rho));
  }
}

float PlasticBrdf::coat_weight(const Vec3& wi) const { return base_.coat_weight(wi, albedo_(550.f)); }

BrdfSample PlasticBrdf::sample(const Vec3& wi, Vec2 u) const {
  return CoatedBase::sample_mix(dist_, coat_weight(wi), wi, u, [this](const Vec3& a, const Vec3& b) { return pdf(a, b); });
}

float PlasticBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  return CoatedBase::pdf_mix(dist_, coat_weight(wi), wi, wo);
}

}  // namespace facet
