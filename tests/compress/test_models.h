// Test-only BRDFs for the compression tests: an anisotropic GGX conductor-like model with a
// spectral diffuse base, spectral Schlick F0 and an optional wavelength-dependent roughness
// (Walter et al. 2007 GGX, anisotropic form of Heitz 2014 with height-correlated Smith
// masking), and a wrapper that corrupts another BRDF's values (NaN, negative, huge) or keeps
// them only in part of the domain. And the red plastic stand-in's 195-band RGL file.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "brdf/measured_writer.h"
#include "brdf/model_registry.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "compress/compress.h"

namespace facet::test {

/// The red plastic (a coloured base, albedo 0.05-0.75 over six knots, under a smooth coat, α
/// 0.08) as the RGL acquisition measures it (the database preset: 195 bands over 360-1000 nm,
/// isotropic), written to DIR/red.bsdf and loaded as a measured file.
inline BrdfPtr red_plastic_file(const std::string& dir) {
  const BrdfPtr plastic = make_model(
      "plastic", ModelParams::parse({"albedo=0.05,0.08,0.1,0.3,0.7,0.75", "wavelengths=380,450,520,580,640,800", "alpha=0.08"},
                                    "test"));
  MeasuredWriteOptions mo;
  mo.isotropic = true;
  mo.progress = false;
  write_measured(*plastic, dir + "/red.bsdf", mo);
  return compress::load_material_file(dir + "/red.bsdf");
}

class TestGgx final : public Brdf {
 public:
  float ax = 0.2f, ay = 0.2f;
  SpectrumTable rho_d = SpectrumTable::constant(0.1f);
  SpectrumTable f0 = SpectrumTable::constant(0.9f);
  float alpha_exponent = 0.f;   ///< α(λ) = α·(λ/550)^k: a lobe whose width changes with λ
  std::vector<float> native;    ///< if set, bands() (eval_bands path)
  float diffuse_pick = 0.3f;
 private:
  std::vector<float> scale_, rd_, f0_;
 public:

  std::string describe() const override { return "test anisotropic GGX"; }
  std::span<const float> bands() const override { return native; }

  float value(const Vec3& wi, const Vec3& wo, float lambda) const {
    if (!(wi.z > 0) || !(wo.z > 0)) return 0.f;
    float s = alpha_exponent != 0 ? std::pow(lambda / 550.f, alpha_exponent) : 1.f;
    double axl = ax * s, ayl = ay * s;
    Vec3 h = normalize(wi + wo);
    double d = double(h.x) * h.x / (axl * axl) + double(h.y) * h.y / (ayl * ayl) + double(h.z) * h.z;
    double D = 1.0 / (kPiD * axl * ayl * d * d);
    auto lambda_fn = [&](const Vec3& w) {
      double t = (axl * axl * w.x * w.x + ayl * ayl * w.y * w.y) / (double(w.z) * w.z);
      return 0.5 * (-1.0 + std::sqrt(1.0 + t));
    };
    double G = 1.0 / (1.0 + lambda_fn(wi) + lambda_fn(wo));
    double c = std::max(0.f, dot(wi, h));
    double F0 = f0(lambda);
    double F = F0 + (1 - F0) * std::pow(1 - c, 5.0);
    return float(rho_d(lambda) * kInvPi + D * G * F / (4.0 * wi.z * wo.z));
  }

  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override {
    for (size_t k = 0; k < lambda.size(); ++k) out[k] = value(wi, wo, lambda[k]);
  }

  /// Call after setting `native`: tabulates the per-band spectral factors so eval_bands
  /// computes the geometry once per pair (the same values as eval at the band wavelengths).
  void prepare_bands() {
    scale_.clear(); rd_.clear(); f0_.clear();
    for (float l : native) {
      scale_.push_back(alpha_exponent != 0 ? std::pow(l / 550.f, alpha_exponent) : 1.f);
      rd_.push_back(rho_d(l));
      f0_.push_back(f0(l));
    }
  }
  void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const override {
    if (scale_.size() != out.size()) return eval(wi, wo, native, out);
    if (!(wi.z > 0) || !(wo.z > 0)) {
      for (auto& v : out) v = 0;
      return;
    }
    Vec3 h = normalize(wi + wo);
    double c = std::max(0.f, dot(wi, h)), fw = std::pow(1 - c, 5.0);
    double ti = (double(ax) * ax * wi.x * wi.x + double(ay) * ay * wi.y * wi.y) / (double(wi.z) * wi.z);
    double to = (double(ax) * ax * wo.x * wo.x + double(ay) * ay * wo.y * wo.y) / (double(wo.z) * wo.z);
    double hx = double(h.x) * h.x / (double(ax) * ax), hy = double(h.y) * h.y / (double(ay) * ay), hz = double(h.z) * h.z;
    for (size_t b = 0; b < out.size(); ++b) {
      double s = scale_[b], s2 = s * s;
      double d = (hx + hy) / s2 + hz;
      double D = 1.0 / (kPiD * ax * ay * s2 * d * d);
      double G = 1.0 / (1.0 + 0.5 * (-1 + std::sqrt(1 + s2 * ti)) + 0.5 * (-1 + std::sqrt(1 + s2 * to)));
      double F = f0_[b] + (1 - f0_[b]) * fw;
      out[b] = float(rd_[b] * kInvPi + D * G * F / (4.0 * wi.z * wo.z));
    }
  }

  // h ∝ D(h) cos θh (at 550 nm), mixed with cosine sampling.
  Vec3 sample_h(Vec2 u) const {
    double phi = std::atan2(ay * std::sin(2 * kPiD * u.y), ax * std::cos(2 * kPiD * u.y));
    double c = std::cos(phi), s = std::sin(phi);
    double a2 = 1.0 / (c * c / (ax * ax) + s * s / (ay * ay));
    double t2 = a2 * u.x / std::max(1e-12, 1.0 - u.x);
    double ct = 1.0 / std::sqrt(1 + t2), st = std::sqrt(std::max(0.0, 1 - ct * ct));
    return Vec3{float(st * c), float(st * s), float(ct)};
  }
  float pdf_h(const Vec3& h) const {
    if (!(h.z > 0)) return 0.f;
    double d = double(h.x) * h.x / (ax * ax) + double(h.y) * h.y / (ay * ay) + double(h.z) * h.z;
    return float(h.z / (kPiD * ax * ay * d * d));
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override {
    if (!(wi.z > 0)) return {};
    Vec3 wo;
    if (u.x < diffuse_pick) {
      wo = sample_cosine_hemisphere({u.x / diffuse_pick, u.y});
    } else {
      Vec3 h = sample_h({(u.x - diffuse_pick) / (1 - diffuse_pick), u.y});
      wo = normalize(reflect(wi, h));
    }
    float p = pdf(wi, wo);
    if (!(wo.z > 0) || !(p > 0)) return {};
    return {wo, p};
  }
  float pdf(const Vec3& wi, const Vec3& wo) const override {
    if (!(wi.z > 0) || !(wo.z > 0)) return 0.f;
    Vec3 h = normalize(wi + wo);
    float c = dot(wi, h);
    float ps = c > 0 ? pdf_h(h) / (4 * c) : 0.f;
    return diffuse_pick * cosine_hemisphere_pdf(wo.z) + (1 - diffuse_pick) * ps;
  }
};

/// Wraps a BRDF and rewrites its values: f(wi, wo, λ, value) → new value.
class EditedBrdf final : public Brdf {
 public:
  EditedBrdf(const Brdf& base, std::function<float(const Vec3&, const Vec3&, float, float)> edit)
      : base_(base), edit_(std::move(edit)) {}
  std::string describe() const override { return "edited " + base_.describe(); }
  std::span<const float> bands() const override { return base_.bands(); }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override {
    base_.eval(wi, wo, lambda, out);
    for (size_t k = 0; k < lambda.size(); ++k) out[k] = edit_(wi, wo, lambda[k], out[k]);
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override { return base_.sample(wi, u); }
  float pdf(const Vec3& wi, const Vec3& wo) const override { return base_.pdf(wi, wo); }

 private:
  const Brdf& base_;
  std::function<float(const Vec3&, const Vec3&, float, float)> edit_;
};

}  // namespace facet::test
