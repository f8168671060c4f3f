// Spectra: tables, band interpolation, the RGB basis and its colour measurement (see spectrum.h).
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
  return detail::band_lerp_with(bands, lambda, [&](float l) {
    return static_cast<int>(std::upper_bound(bands.begin(), bands.end(), l) - bands.begin()) - 1;
  });
}

void rgb_basis(float lambda, float out[3]) {
  using rgb_basis_table::kBasis;
  float x = (lambda - kRgbLambdaMin) * (1.f / kRgbStep);
  if (!(x > 0.f)) x = 0.f;  // below the range, and NaN: the first node
  int i = std::min(int(x), kRgbNodes - 2);
  float t = std::min(x - float(i), 1.f);
  for (int k = 0; k < 3; ++k) out[k] = (1.f - t) * kBasis[i][k] + t * kBasis[i + 1][k];
}

std::vector<float> rgb_node_wavelengths() {
  std::vector<float> l(kRgbNodes);
  for (int i = 0; i < kRgbNodes; ++i) l[size_t(i)] = rgb_node_lambda(i);
  return l;
}

void rgb_from_spectrum(std::span<const float> s, float out[3]) {
  if (s.size() != size_t(kRgbNodes)) fail("rgb_from_spectrum: need ", kRgbNodes, " values, got ", s.size());
  for (int k = 0; k < 3; ++k) {
    double acc = 0;
    for (int i = 0; i < kRgbNodes; ++i) acc += double(rgb_basis_table::kColour[k][i]) * s[size_t(i)];
    out[k] = float(acc);
  }
}

}  // namespace facet
