// Colour conversions for the spectral renderer: XYZ → linear sRGB (REFERENCES.md §6 matrix),
// the XYZ of a spectrum, Planck's law, and RGB → spectrum upsampling after Jakob & Hanika 2019
// ("A Low-Dimensional Function Space for Efficient Spectral Upsampling"): a reflectance is the
// sigmoid of a quadratic in λ, s(λ) = S(c0·x² + c1·x + c2) with S(t) = ½ + t / (2√(1+t²)), so
// it lies in (0, 1) at every λ. The three coefficients are fitted per colour by damped
// Gauss–Newton (Levenberg–Marquardt) on the linear-sRGB residual under D65, with the gray →
// target continuation the paper uses, instead of the paper's precomputed 3-D table: scenes
// hold a handful of colours, and a fit takes microseconds.
#pragma once

#include <array>
#include <functional>

namespace facet::render {

using Rgb = std::array<float, 3>;

/// Linear sRGB (D65 white) from CIE XYZ.
Rgb xyz_to_linear_srgb(float x, float y, float z);

/// XYZ of a spectral radiance or reflectance s(λ), normalised by ∫ȳ (so s ≡ 1 has Y = 1),
/// integrated on the CIE table's 5 nm grid (exact for a piecewise-linear s on that grid).
std::array<double, 3> spectrum_to_xyz(const std::function<float(float)>& s);

/// Planck's law: spectral radiance of a black body at `kelvin`, W·sr⁻¹·m⁻²·nm⁻¹.
double planck(double lambda_nm, double kelvin);

/// Coefficients of a sigmoid-quadratic reflectance (x = (λ − 360) / 470 ∈ [0, 1]).
struct SigmoidCoeffs {
  double c0 = 0, c1 = 0, c2 = 0;
  float operator()(float lambda) const;
};

/// Fit the reflectance whose linear-sRGB colour under D65 is `rgb` (each in [0, 1]). Gray
/// inputs come out exactly constant. `residual`, if given, receives the max |rgb error| left
/// (non-zero only for colours outside what a reflectance can reach).
SigmoidCoeffs fit_sigmoid_rgb(const Rgb& rgb, double* residual = nullptr);

}  // namespace facet::render
