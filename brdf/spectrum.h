// Spectra as functions of wavelength (nm): piecewise-linear tables, interpolation between a
// material's native bands, and the linear RGB-to-spectrum basis used for RGB measured data.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace facet {

/// Piecewise-linear spectrum through (lambda[i], value[i]); constant beyond the ends.
class SpectrumTable {
 public:
  SpectrumTable() = default;
  SpectrumTable(std::vector<float> lambda, std::vector<float> value);
  static SpectrumTable constant(float v);
  float operator()(float lambda) const;
  bool empty() const { return lambda_.empty(); }
  const std::vector<float>& wavelengths() const { return lambda_; }
  const std::vector<float>& values() const { return value_; }

 private:
  std::vector<float> lambda_, value_;
};

/// Where λ falls among ascending band wavelengths: value = (1−t)·v[i0] + t·v[i1], with the
/// weight clamped so that λ outside the bands takes the end value.
struct BandLerp {
  int i0 = 0, i1 = 0;
  float t = 0;
};
BandLerp band_lerp(std::span<const float> bands, float lambda);

/// Linear RGB → spectrum upsampling for RGB measured data: s(λ) = r·B_r(λ) + g·B_g(λ) +
/// b·B_b(λ) with smooth, non-negative basis curves that sum to one at every λ, so white stays
/// white and a reflectance ≤ 1 stays ≤ 1. Nominal channel wavelengths for RGB data:
constexpr float kRgbNominal[3] = {610.f, 550.f, 465.f};
/// The wavelengths over which RGB data are turned into spectra (the CIE tables' range, where
/// the renderer's film samples wavelengths); beyond them rgb_basis() holds its end values.
constexpr float kRgbLambdaMin = 360.f, kRgbLambdaMax = 830.f;
void rgb_basis(float lambda, float out[3]);

}  // namespace facet
