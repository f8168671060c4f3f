// Test-only analytic material for the RGL reader and virtual acquisition: an anisotropic GGX
// conductor (Walter et al. 2007; Heitz 2014 for the anisotropic NDF and the height-correlated
// Smith masking-shadowing G2 = 1/(1 + Λ(wi) + Λ(wo))) with a smooth spectral Schlick Fresnel.
// It exposes ndf() so that acquisition tabulates D exactly. Reciprocal and symmetric under
// x → −x and y → −y (so reductions 2 and 4 are exact for it). Header-only so that the
// benchmark can use it too.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "brdf/brdf.h"
#include "brdf/sampling.h"

namespace facet::test {

class TestAnisoGgx final : public Brdf {
 public:
  /// grey: a wavelength-independent Fresnel (F0 = 0.6), for RGB round trips.
  TestAnisoGgx(float alpha_x, float alpha_y, bool grey = false)
      : ax_(alpha_x), ay_(alpha_y), grey_(grey) {}

  std::string describe() const override {
    return "test anisotropic GGX, alpha " + std::to_string(ax_) + " x " + std::to_string(ay_);
  }
  /// Schlick's F0, varying smoothly with wavelength between 0.2 and 0.9.
  static float f0(float lambda) { return 0.55f + 0.35f * std::cos((lambda - 400.f) / 150.f); }

  float d(const Vec3& h) const {
    if (!(h.z > 0.f)) return 0.f;
    float e = (h.x * h.x) / (ax_ * ax_) + (h.y * h.y) / (ay_ * ay_) + h.z * h.z;
    return 1.f / (kPi * ax_ * ay_ * e * e);
  }
  float lambda_smith(const Vec3& w) const {
    float t2 = (ax_ * ax_ * w.x * w.x + ay_ * ay_ * w.y * w.y) / (w.z * w.z);
    return 0.5f * (-1.f + std::sqrt(1.f + t2));
  }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override {
    if (!(wi.z > 0.f && wo.z > 0.f)) {
      std::fill(out.begin(), out.end(), 0.f);
      return;
    }
    Vec3 h = normalize(wi + wo);
    float g2 = 1.f / (1.f + lambda_smith(wi) + lambda_smith(wo));
    float common = d(h) * g2 / (4.f * wi.z * wo.z);
    float c = std::clamp(dot(wi, h), 0.f, 1.f), m = std::pow(1.f - c, 5.f);
    for (size_t k = 0; k < lambda.size(); ++k) {
      float f = grey_ ? 0.6f : f0(lambda[k]);
      out[k] = (f + (1.f - f) * m) * common;
    }
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override {
    Vec3 wo = sample_cosine_hemisphere(u);
    return {wo, cosine_hemisphere_pdf(wo.z)};
  }
  float pdf(const Vec3&, const Vec3& wo) const override { return cosine_hemisphere_pdf(wo.z); }
  std::optional<float> ndf(const Vec3& h) const override { return d(h); }

 private:
  float ax_, ay_;
  bool grey_;
};

/// The same material without ndf(), so that acquisition must extract D by power iteration.
class TestGgxNoNdf final : public Brdf {
 public:
  TestGgxNoNdf(float ax, float ay) : m_(ax, ay) {}
  std::string describe() const override { return m_.describe() + " (no ndf)"; }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> l,
            std::span<float> out) const override { m_.eval(wi, wo, l, out); }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override { return m_.sample(wi, u); }
  float pdf(const Vec3& wi, const Vec3& wo) const override { return m_.pdf(wi, wo); }

 private:
  TestAnisoGgx m_;
};

}  // namespace facet::test

#include <random>
#include <vector>

namespace facet::test {

/// Median and 99th percentile of |fr − fr_ref| / fr_ref over random direction pairs (wi and wo
/// uniform on the hemisphere, both with cos θ ≥ min_cos) at the given wavelengths; pairs where
/// fr_ref is 0 are skipped.
struct RelErrorStats {
  double median = 0, p99 = 0;
  size_t count = 0;
};
inline RelErrorStats relative_error(const Brdf& brdf, const Brdf& ref, int pairs,
                                    std::vector<float> lambda, uint64_t seed = 1,
                                    float min_cos = 0.f) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  std::vector<double> err;
  std::vector<float> a(lambda.size()), b(lambda.size());
  for (int p = 0; p < pairs; ++p) {
    Vec3 wi = sample_uniform_hemisphere({uni(rng), uni(rng)});
    Vec3 wo = sample_uniform_hemisphere({uni(rng), uni(rng)});
    if (wi.z < min_cos || wo.z < min_cos) continue;
    brdf.eval(wi, wo, lambda, a);
    ref.eval(wi, wo, lambda, b);
    for (size_t k = 0; k < lambda.size(); ++k)
      if (b[k] > 0) err.push_back(std::abs(a[k] - b[k]) / b[k]);
  }
  RelErrorStats s;
  s.count = err.size();
  if (err.empty()) return s;
  std::sort(err.begin(), err.end());
  s.median = err[err.size() / 2];
  s.p99 = err[std::min(err.size() - 1, size_t(0.99 * err.size()))];
  return s;
}

}  // namespace facet::test

namespace facet::test {

/// pdf(wi, wo), but 0 within 1e-6 of the horizon. tests/support/chi2's Simpson nodes on the
/// cell edge cos θ = 0 land at ±1e-17 rather than exactly 0 (z0 + a·dz), so the lower cells
/// would pick up the (non-zero) RGL density at the horizon: ~13 cells with expected counts
/// of 5–11 that no sample can reach, which alone adds ~100 to χ². Zeroing a band of measure
/// 1e-6 changes no integral measurably. (Reported for a fix in chi2.cpp itself.)
inline float pdf_above_horizon(const Brdf& b, const Vec3& wi, const Vec3& wo) {
  return wo.z > 1e-6f ? b.pdf(wi, wo) : 0.f;
}

}  // namespace facet::test
