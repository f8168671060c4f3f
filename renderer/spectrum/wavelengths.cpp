// Hero-wavelength sampling (see wavelengths.h).
#include "renderer/spectrum/wavelengths.h"

#include <cmath>

#include "brdf/util/error.h"

namespace facet::render {
namespace {

// std::fmin(std::fmax(l, lo), hi) for lo ≤ hi (neither NaN), NaN l giving lo like fmax does,
// without the two libm calls the compiler emits for fmin/fmax.
inline float clamp_range(float l, float lo, float hi) { return l > hi ? hi : (l >= lo ? l : lo); }

}  // namespace

WavelengthSampler::WavelengthSampler(float lambda_min, float lambda_max)
    : min_(lambda_min), max_(lambda_max) {
  if (!(lambda_min >= 300.f && lambda_max <= 1000.f && lambda_min < lambda_max))
    fail("sensor wavelength range must satisfy 300 ≤ min < max ≤ 1000 nm, got [", lambda_min, ", ",
         lambda_max, "]");
  visible_ = lambda_min == 360.f && lambda_max == 830.f;
}

float WavelengthSampler::sample_one(float u) const {
  if (visible_) {
    // Inverse CDF of pdf(λ) = 0.0039398042 / cosh²(0.0072 (λ − 538)) on [360, 830].
    float l = 538.f - 138.888889f * std::atanh(0.85691062f - 1.82750197f * u);
    return clamp_range(l, min_, max_);
  }
  return min_ + u * (max_ - min_);
}

float WavelengthSampler::pdf(float lambda) const {
  if (!(lambda >= min_ && lambda <= max_)) return 0.f;
  if (visible_) {
    float c = std::cosh(0.0072f * (lambda - 538.f));
    return 0.0039398042f / (c * c);
  }
  return 1.f / (max_ - min_);
}

void WavelengthSampler::sample(float u, SampledSpectrum& lambda, SampledSpectrum& pdf_out) const {
  for (int k = 0; k < kWavelengths; ++k) {
    float uk = u + float(k) / kWavelengths;
    if (uk >= 1.f) uk -= 1.f;
    if (visible_) {
      // With v = 0.85691062 − 1.82750197·u, λ = 538 − 138.888889·atanh(v) and, as
      // 0.0072 × 138.888889 = 1, cosh²(0.0072 (λ − 538)) = cosh²(atanh v) = 1 / (1 − v²):
      // the density needs no transcendental function.
      float v = 0.85691062f - 1.82750197f * uk;
      float l = 538.f - 138.888889f * 0.5f * std::log((1.f + v) / (1.f - v));
      lambda[k] = clamp_range(l, min_, max_);
      pdf_out[k] = 0.0039398042f * (1.f - v * v);
    } else {
      lambda[k] = min_ + uk * (max_ - min_);
      pdf_out[k] = 1.f / (max_ - min_);
    }
  }
}

}  // namespace facet::render
