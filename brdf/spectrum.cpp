// Spectra: tables, band interpolation, RGB basis (see spectrum.h).
#include "brdf/spectrum.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet {

SpectrumTable::SpectrumTable(std::vector<float> lambda, std::vector<float> value)
    : lambda_(std::move(lambda)), value_(std::move(value)) {
  if (lambda_.size() != value_.size() || lambda_.empty())
    fail("SpectrumTable: need as many values as wavelengths, at least one");
  for (size_t i = 1; i < lambda_.size(); ++i)
    if (!(lambda_[i] > lambda_[i - 1])) fail("SpectrumTable: wavelengths must increase");
}

SpectrumTable SpectrumTable::constant(float v) { return SpectrumTable({550.f}, {v}); }

float SpectrumTable::operator()(float lambda) const {
  if (lambda_.empty()) return 0.f;
  BandLerp b = band_lerp(lambda_, lambda);
  return (1 - b.t) * value_[b.i0] + b.t * value_[b.i1];
}

BandLerp band_lerp(std::span<const float> bands, float lambda) {
  BandLerp r;
  int n = static_cast<int>(bands.size());
  if (n <= 1 || !(lambda > bands[0])) return r;  // also catches NaN
  if (lambda >= bands[n - 1]) {
    r.i0 = r.i1 = n - 1;
    return r;
  }
  int hi = static_cast<int>(std::upper_bound(bands.begin(), bands.end(), lambda) - bands.begin());
  r.i0 = hi - 1;
  r.i1 = hi;
  r.t = (lambda - bands[r.i0]) / (bands[r.i1] - bands[r.i0]);
  r.t = std::clamp(r.t, 0.f, 1.f);
  return r;
}

void rgb_basis(float lambda, float out[3]) {
  // Logistic edges at 490 nm (blue→green) and 590 nm (green→red), 20 nm wide.
  float blue = 1.f / (1.f + std::exp((lambda - 490.f) / 20.f));
  float red = 1.f / (1.f + std::exp(-(lambda - 590.f) / 20.f));
  out[0] = red;
  out[2] = blue;
  out[1] = std::max(0.f, 1.f - red - blue);
}

}  // namespace facet
