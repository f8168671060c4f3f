// A Lambertian base seen through a smooth dielectric coat of index η (the layered form of
// Weidlich & Wilkie 2007 that renderers call "plastic"), shared by plastic.h and glossy.h:
//   fbase = (1 − F(cos θi))·(1 − F(cos θo))·ρ / (π η² (1 − ρ·F̄int)),
// F̄int = 2∫₀¹ F(μ, 1/η) μ dμ the coat's diffuse reflectance seen from inside (which sums the
// base–coat inter-reflections); and the probability of sampling the coat rather than the base
// at wi, the coat's share of what leaves toward wi.
#pragma once

#include <algorithm>
#include <cmath>

#include "brdf/analytic/fresnel.h"
#include "brdf/analytic/microfacet.h"
#include "brdf/brdf.h"
#include "brdf/sampling.h"
#include "brdf/vec.h"

namespace facet {

class CoatedBase {
 public:
  explicit CoatedBase(float ior) : ior_(ior) {
    // F̄int by the midpoint rule (F is smooth except at the critical angle, where 4096 steps
    // leave an error far below 1e-4).
    const int n = 4096;
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double mu = (i + 0.5) / n;
      s += fresnel_dielectric(mu, 1.0 / ior) * mu;
    }
    f_int_ = 2.0 * s / n;
  }
  /// (1 − F(cos θi))·(1 − F(cos θo)) / (π η²): the base term without its albedo factor.
  double through(const Vec3& wi, const Vec3& wo) const {
    return (1 - fresnel_dielectric(wi.z, ior_)) * (1 - fresnel_dielectric(wo.z, ior_)) / (kPiD * double(ior_) * ior_);
  }
  /// The base's albedo factor ρ / (1 − ρ·F̄int).
  double albedo_factor(double rho) const { return rho / (1 - rho * f_int_); }
  /// Probability of sampling the coat at wi (ρ: the base's albedo at 550 nm), in [0.1, 0.9].
  float coat_weight(const Vec3& wi, double rho) const {
    const double f = fresnel_dielectric(wi.z, ior_);
    return float(std::clamp(f / (f + (1 - f) * rho + 1e-6), 0.1, 0.9));
  }
  double f_int() const { return f_int_; }

  /// The sampler both coated models use: with probability w (coat_weight) the coat's visible
  /// normals of `coat`, else cosine; `pdf` is the model's own density of the mix (below).
  template <class Pdf>
  static BrdfSample sample_mix(const MicrofacetDistribution& coat, float w, const Vec3& wi, Vec2 u, const Pdf& pdf) {
    if (!(wi.z > 0)) return {};
    Vec3 wo;
    if (u.x < w) {
      Vec3 h = coat.sample_h(wi, {std::min(u.x / w, 0.99999994f), u.y});
      if (!(dot(wi, h) > 0)) return {};
      wo = normalize(reflect(wi, h));
    } else {
      wo = sample_cosine_hemisphere({std::min((u.x - w) / (1 - w), 0.99999994f), u.y});
    }
    if (!(wo.z > 0)) return {};
    float p = pdf(wi, wo);
    if (!(p > 0) || !std::isfinite(p)) return {};
    return {wo, p};
  }
  /// The density of that mix.
  static float pdf_mix(const MicrofacetDistribution& coat, float w, const Vec3& wi, const Vec3& wo) {
    if (!(wi.z > 0 && wo.z > 0)) return 0.f;
    Vec3 h = normalize(wi + wo);
    float p = w * coat.reflect_pdf(wi, wo, h) + (1 - w) * cosine_hemisphere_pdf(wo.z);
    return std::isfinite(p) ? p : 0.f;
  }

 private:
  float ior_;
  double f_int_ = 0;
};

}  // namespace facet
