// Colour conversions for the spectral renderer: XYZ → linear sRGB (REFERENCES.md §6 matrix),
// the XYZ of a spectrum, and Planck's law.
// RGB → spectrum: every RGB quantity of facet — scene colours (reflectances and emissions,
// spectrum_curve.h), environment-map texels, RGB measured data and RGB factored models — is
// upsampled by the one linear basis of brdf/spectrum.h (rgb_basis). Scene colours used the
// Jakob & Hanika 2019 sigmoid-of-a-quadratic, fitted per colour, until the basis was made
// exact; measured against the exact integral of the 5 nm tables under D65 (linear sRGB):
//   worst |error| over 300 random colours in [0,1]³: basis 9.4e-5 (the tables' white point,
//   W − 1 = (+9.5e-5, −1.8e-5, −9.4e-5)), Jakob–Hanika 9.9e-4; yellow (1, 1, 0): basis
//   (1.000095, 0.999982, 0), Jakob–Hanika (1.0057, 1.0013, 0.0029) — the sigmoid cannot reach
//   it; the logistic basis RGB data used before both: 0.15 (red → 0.92, 0.10, −0.03).
//   Under illuminant A (2856 K), where the two are different metamers, they agree to ≤ 0.016
//   (orange (0.8, 0.35, 0.1): 0.745/0.331/−0.022 against 0.729/0.347/−0.030).
// So the basis serves scene colours too: the same RGB is the same spectrum whether it is a
// diffuse colour, a texel or measured data (so they match under every light and after every
// bounce), it is exact, linear (an emission needs no normalisation by its maximum) and needs
// no fit per colour; the sigmoid's smoothness buys nothing a renderer sees.
#pragma once

#include <array>
#include <functional>

namespace facet::render {

using Rgb = std::array<float, 3>;

/// Linear sRGB (D65 white) from CIE XYZ.
Rgb xyz_to_linear_srgb(float x, float y, float z);

/// XYZ of a spectral radiance or reflectance s(λ), normalised by ∫ȳ (so s ≡ 1 has Y = 1),
/// integrated by the trapezoid rule on the CIE table's 5 nm grid.
std::array<double, 3> spectrum_to_xyz(const std::function<float(float)>& s);

/// Planck's law: spectral radiance of a black body at `kelvin`, W·sr⁻¹·m⁻²·nm⁻¹.
double planck(double lambda_nm, double kelvin);

}  // namespace facet::render
