// Microfacet conductor / dielectric-reflection BRDF (see microfacet_brdf.h).
#include "brdf/analytic/microfacet_brdf.h"

#include <cmath>

#include "brdf/analytic/fresnel.h"
#include "brdf/util/error.h"

namespace facet {

float FresnelSpec::reflectance(float cos_theta, float lambda_nm) const {
  switch (kind) {
    case Kind::Perfect: return 1.f;
    case Kind::Conductor:
      return float(fresnel_conductor(cos_theta, conductor.eta(lambda_nm), conductor.k(lambda_nm)));
    case Kind::Dielectric: {
      double l = std::max(1e-3, double(lambda_nm) * 1e-3);  // µm
      return float(fresnel_dielectric(cos_theta, cauchy_a + cauchy_b / (l * l)));
    }
  }
  return 0.f;
}

MicrofacetBrdf::MicrofacetBrdf(NdfKind kind, float alpha_x, float alpha_y, FresnelSpec fresnel,
                               bool two_sided)
    : dist_(kind, alpha_x, alpha_y), fresnel_(std::move(fresnel)), two_sided_(two_sided) {
  if (!(alpha_x > 0 && alpha_y > 0 && std::isfinite(alpha_x) && std::isfinite(alpha_y)))
    fail("microfacet BRDF: roughness alpha_x, alpha_y must be positive and finite, got ",
         alpha_x, ", ", alpha_y);
  if (fresnel_.kind == FresnelSpec::Kind::Dielectric && !(fresnel_.cauchy_a > 0))
    fail("microfacet dielectric: ior must be positive, got ", fresnel_.cauchy_a);
}

std::string MicrofacetBrdf::describe() const {
  bool conductor = fresnel_.kind != FresnelSpec::Kind::Dielectric;
  return str(dist_.kind() == NdfKind::Ggx ? "GGX" : "Beckmann",
             conductor ? " conductor " : " dielectric (reflection only) ", fresnel_.name,
             ", alpha_x=", dist_.alpha_x(), " alpha_y=", dist_.alpha_y());
}

void MicrofacetBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                          std::span<float> out) const {
  for (auto& v : out) v = 0.f;
  if (!(wi.z > 0 && wo.z > 0)) return;
  Vec3 h = normalize(wi + wo);
  float c = dot(wi, h);
  float common = 0.25f * dist_.D(h) * dist_.G2_over_cos(wi, wo);
  if (!(common > 0) || !std::isfinite(common)) return;
  for (size_t k = 0; k < lambda.size(); ++k) out[k] = common * fresnel_.reflectance(c, lambda[k]);
}

BrdfSample MicrofacetBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (!(wi.z > 0)) return {};
  Vec3 h = dist_.sample_h(wi, u);
  float c = dot(wi, h);
  if (!(c > 0)) return {};
  Vec3 wo = normalize(reflect(wi, h));
  if (!(wo.z > 0)) return {};
  // The pdf is evaluated at the half vector of (wi, wo) as pdf() would recompute it, so that
  // sample() and pdf() agree to rounding.
  float p = pdf(wi, wo);
  if (!(p > 0) || !std::isfinite(p)) return {};
  return {wo, p};
}

float MicrofacetBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  Vec3 h = normalize(wi + wo);
  float p = dist_.reflect_pdf(wi, wo, h);
  return std::isfinite(p) ? p : 0.f;
}

}  // namespace facet
