// Spectra as functions of wavelength (nm): piecewise-linear tables, interpolation between a
// material's native bands, and the one RGB ↔ spectrum conversion of facet, used for every RGB
// quantity — RGB measured data (RGL RGB, MERL), RGB factored models, environment-map texels and
// scene colours (renderer/spectrum/spectrum_curve.h):
//  - rgb_basis(λ): s(λ) = r·b_R(λ) + g·b_G(λ) + b·b_B(λ), three non-negative curves tabulated
//    every 5 nm over 360–830 nm (the CIE tables' grid), linear in between, end values beyond.
//    They sum to one (gray stays exactly flat, rgb ∈ [0,1]³ gives a reflectance in [0, 1]) and
//    each has the linear-sRGB colour of its primary under D65: the spectrum of c renders as c
//    (to the 5 nm tables' white point, |W − 1| ≤ 9.5e-5). Linear and a table lookup, so a BRDF
//    table can be upsampled per evaluation. The curves are the smoothest such partition of
//    unity, by a small quadratic programme solved offline: tools/make_rgb_basis.cpp says how;
//    the numbers are in rgb_basis_table.cpp.
//  - rgb_from_spectrum: the inverse measurement — the linear-sRGB colour under D65 of a spectrum
//    sampled at the same nodes, normalised so that s ≡ 1 is (1, 1, 1); rgb_from_spectrum of the
//    rgb_basis spectrum of c is c. Virtual acquisition uses it to write RGB files.
// It replaces a pair of logistic edges (490 and 590 nm, 20 nm wide) that lost saturation: linear
// sRGB red came back under D65 as (0.92, 0.10, −0.03), green as (0.14, 0.82, 0.12).
#pragma once

#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "brdf/util/interval_index.h"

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

namespace detail {
// band_lerp around its search: `below(λ)` is the largest i with bands[i] ≤ λ, for λ strictly
// inside the bands.
template <class Below>
inline BandLerp band_lerp_with(std::span<const float> bands, float lambda, const Below& below) {
  BandLerp r;
  int n = static_cast<int>(bands.size());
  if (n <= 1 || !(lambda > bands[0])) return r;  // also catches NaN
  if (lambda >= bands[n - 1]) {
    r.i0 = r.i1 = n - 1;
    return r;
  }
  r.i0 = below(lambda);
  r.i1 = r.i0 + 1;
  r.t = (lambda - bands[r.i0]) / (bands[r.i1] - bands[r.i0]);
  r.t = std::clamp(r.t, 0.f, 1.f);
  return r;
}
}  // namespace detail

/// The same, its search in O(1) through an index built over `bands` (util/interval_index.h).
/// Inline: the factored model calls it at each of the four wavelengths per evaluation.
inline BandLerp band_lerp(std::span<const float> bands, float lambda, const IntervalIndex& index) {
  return detail::band_lerp_with(bands, lambda, [&](float l) { return static_cast<int>(index.interval(l)); });
}

/// Nominal channel wavelengths of RGB data (the dominant wavelengths of the sRGB primaries):
/// labels of the R, G, B bands (bands(), .fbrdf files), not where the spectrum is sampled.
constexpr float kRgbNominal[3] = {610.f, 550.f, 465.f};
/// The wavelengths over which RGB is turned into spectra (the CIE tables' range, where the
/// renderer's film samples wavelengths); beyond them rgb_basis() holds its end values. Nodes
/// of the basis and of rgb_from_spectrum: every kRgbStep nm from kRgbLambdaMin.
constexpr float kRgbLambdaMin = 360.f, kRgbLambdaMax = 830.f, kRgbStep = 5.f;
constexpr int kRgbNodes = 95;
inline float rgb_node_lambda(int i) { return kRgbLambdaMin + kRgbStep * float(i); }
/// All kRgbNodes node wavelengths: where a spectral model is sampled for its colour.
std::vector<float> rgb_node_wavelengths();

/// (b_R, b_G, b_B)(λ): non-negative, summing to one (to float rounding) at every λ.
void rgb_basis(float lambda, float out[3]);
/// Linear sRGB under D65 (white-normalised) of a spectrum given at the kRgbNodes node
/// wavelengths (piecewise linear between them); s.size() must be kRgbNodes.
void rgb_from_spectrum(std::span<const float> s, float out[3]);

namespace rgb_basis_table {  // rgb_basis_table.cpp (generated)
extern const float kBasis[kRgbNodes][3];
extern const float kColour[3][kRgbNodes];
}  // namespace rgb_basis_table

}  // namespace facet
