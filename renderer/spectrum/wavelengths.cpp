// Hero-wavelength sampling (see wavelengths.h).
#include "renderer/spectrum/wavelengths.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet::render {
namespace {

// std::fmin(std::fmax(l, lo), hi) for lo ≤ hi (neither NaN), NaN l giving lo like fmax does,
// without the two libm calls the compiler emits for fmin/fmax.
inline float clamp_range(float l, float lo, float hi) { return l > hi ? hi : (l >= lo ? l : lo); }

}  // namespace

namespace {
// Inverse CDF of pdf(λ) = 0.0039398042 / cosh²(0.0072 (λ − 538)) on [360, 830], in double.
double visible_inverse_cdf(double u) { return 538.0 - 138.888889 * std::atanh(0.85691062 - 1.82750197 * u); }
}  // namespace

WavelengthSampler::WavelengthSampler(float lambda_min, float lambda_max)
    : min_(lambda_min), max_(lambda_max) {
  if (!(lambda_min >= 300.f && lambda_max <= 1000.f && lambda_min < lambda_max))
    fail("sensor wavelength range must satisfy 300 ≤ min < max ≤ 1000 nm, got [", lambda_min, ", ",
         lambda_max, "]");
  visible_ = lambda_min == 360.f && lambda_max == 830.f;
  if (visible_) {
    std::vector<float> edge(kSegments + 1);
    for (int i = 0; i <= kSegments; ++i)
      edge[i] = clamp_range(float(visible_inverse_cdf(double(i) / kSegments)), min_, max_);
    edge[0] = min_;
    edge[kSegments] = max_;
    segments_.resize(kSegments);
    for (int i = 0; i < kSegments; ++i) {
      float width = edge[i + 1] - edge[i];
      segments_[i] = {edge[i], width, float(1.0 / kSegments / double(width))};
    }
  }
}

float WavelengthSampler::sample_with_pdf(float u, float& pdf) const {
  if (visible_) {
    float t = u * float(kSegments);
    int i = std::min(kSegments - 1, std::max(0, int(t)));
    const Segment& s = segments_[i];
    pdf = s.pdf;
    return std::min(s.start + (t - float(i)) * s.width, s.start + s.width);
  }
  pdf = 1.f / (max_ - min_);
  return min_ + u * (max_ - min_);
}

float WavelengthSampler::sample_one(float u) const {
  float pdf;
  return sample_with_pdf(u, pdf);
}

float WavelengthSampler::pdf(float lambda) const {
  if (!(lambda >= min_ && lambda <= max_)) return 0.f;
  if (visible_) {
    // The last segment whose start is ≤ λ.
    auto it = std::upper_bound(segments_.begin(), segments_.end(), lambda,
                               [](float l, const Segment& s) { return l < s.start; });
    return (it == segments_.begin() ? segments_.front() : *(it - 1)).pdf;
  }
  return 1.f / (max_ - min_);
}

void WavelengthSampler::sample(float u, SampledSpectrum& lambda, SampledSpectrum& pdf_out) const {
  for (int k = 0; k < kWavelengths; ++k) {
    // u + k/4 wrapped into [0, 1) without a branch (its outcome is a coin flip per sample).
    float uk = u + float(k) / kWavelengths;
    uk -= float(uk >= 1.f);
    lambda[k] = sample_with_pdf(uk, pdf_out[k]);
  }
}

}  // namespace facet::render
