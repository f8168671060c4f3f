// Colour conversions (see color.h).
#include "renderer/spectrum/color.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"
#include "renderer/spectrum/cie.h"

namespace facet::render {

Rgb xyz_to_linear_srgb(float x, float y, float z) {
  return {3.240479f * x - 1.537150f * y - 0.498535f * z,
          -0.969256f * x + 1.875991f * y + 0.041556f * z,
          0.055648f * x - 0.204043f * y + 1.057311f * z};
}

std::array<double, 3> spectrum_to_xyz(const std::function<float(float)>& s) {
  // Trapezoidal rule on the 5 nm grid of the product CMF·s.
  std::array<double, 3> xyz{0, 0, 0};
  for (int i = 0; i < cie::kSamples; ++i) {
    double w = (i == 0 || i == cie::kSamples - 1) ? 0.5 * cie::kStep : cie::kStep;
    double v = s(cie::kLambdaMin + cie::kStep * i);
    xyz[0] += w * cie::kXBar[i] * v;
    xyz[1] += w * cie::kYBar[i] * v;
    xyz[2] += w * cie::kZBar[i] * v;
  }
  for (double& c : xyz) c /= cie::y_integral();
  return xyz;
}

double planck(double lambda_nm, double kelvin) {
  if (!(kelvin > 0)) return 0;
  const double c = 299792458.0, h = 6.62606957e-34, kb = 1.3806488e-23;
  double l = lambda_nm * 1e-9;
  double v = 2 * h * c * c / (std::pow(l, 5) * (std::exp(h * c / (l * kb * kelvin)) - 1));
  return v * 1e-9;  // per nm
}

}  // namespace facet::render
