// Hero-wavelength sampling (REFERENCES.md §6, after pbrt-v4 SampleVisibleWavelengths): four
// wavelengths per path, stratified from one random number (u_k = u + k/4 mod 1), over the
// film's sensor range. Over the full visible range [360, 830] nm the importance function
// pdf(λ) ∝ 1/cosh²(0.0072·(λ − 538)) is used, through its inverse CDF tabulated at 1024
// points and interpolated linearly — so the density actually sampled is piecewise constant
// (equal to the analytic one at each segment's middle to 0.02 %, within 3 % anywhere), costs no logarithm, and is what pdf() returns; over any
// other range, uniform sampling. Either way pdf() is the exact density of the samples, so
// Σ f(λ_k)/pdf(λ_k)/4 is unbiased for ∫f.
#pragma once

#include <array>
#include <vector>

namespace facet::render {

constexpr int kWavelengths = 4;
using SampledSpectrum = std::array<float, kWavelengths>;

class WavelengthSampler {
 public:
  /// Sensor range in nm (lambda_min < lambda_max, both within [300, 1000]).
  WavelengthSampler(float lambda_min = 360.f, float lambda_max = 830.f);
  /// Four stratified wavelengths from u ∈ [0,1), and their densities.
  void sample(float u, SampledSpectrum& lambda, SampledSpectrum& pdf) const;
  /// One wavelength from u ∈ [0,1).
  float sample_one(float u) const;
  float pdf(float lambda) const;
  float lambda_min() const { return min_; }
  float lambda_max() const { return max_; }
  bool visible_importance() const { return visible_; }

 private:
  float sample_with_pdf(float u, float& pdf) const;  ///< one wavelength and its density
  float min_, max_;
  bool visible_;
  static constexpr int kSegments = 1024;
  struct Segment {
    float start;  ///< λ at u = i / kSegments
    float width;  ///< to the next segment's start
    float pdf;    ///< the density on the segment: (1 / kSegments) / width
  };
  std::vector<Segment> segments_;  ///< one per 1/kSegments of u: a sample reads one entry
};

}  // namespace facet::render
