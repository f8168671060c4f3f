// A Lambertian base seen through a smooth dielectric coat of index η (the layered form of
// Weidlich & Wilkie 2007 that renderers call "plastic"), shared by plastic.h and glossy.h:
//   fbase = (1 − F(cos θi))·(1 − F(cos θo))·ρ / (π η² (1 − ρ·F̄int)),
// F̄int = 2∫₀¹ F(μ, 1/η) μ dμ the coat's diffuse reflectance seen from inside (which sums the
// base–coat inter-reflections); and the probability of sampling the coat rather than the base
// at wi, the coat's share of what leaves toward wi.
#pragma once

#include <algorithm>

#include "brdf/analytic/fresnel.h"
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

 private:
  float ior_;
  double f_int_ = 0;
};

}  // namespace facet
