// Colour conversions and the Jakob–Hanika sigmoid fit (see color.h).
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

namespace {

double sigmoid(double t) { return std::isinf(t) ? (t > 0 ? 1.0 : 0.0) : 0.5 + t / (2 * std::sqrt(1 + t * t)); }

// Linear sRGB of the reflectance under D65, normalised so that s ≡ 1 maps to (1, 1, 1)'s
// luminance: XYZ = ∫ CMF·s·D65 / ∫ ȳ·D65.
Rgb sigmoid_rgb(const SigmoidCoeffs& c) {
  double xyz[3] = {0, 0, 0};
  for (int i = 0; i < cie::kSamples; ++i) {
    double w = (i == 0 || i == cie::kSamples - 1) ? 0.5 : 1.0;
    double v = w * c(cie::kLambdaMin + cie::kStep * i) * cie::kD65[i];
    xyz[0] += v * cie::kXBar[i];
    xyz[1] += v * cie::kYBar[i];
    xyz[2] += v * cie::kZBar[i];
  }
  double norm = 0;
  for (int i = 0; i < cie::kSamples; ++i)
    norm += ((i == 0 || i == cie::kSamples - 1) ? 0.5 : 1.0) * cie::kD65[i] * cie::kYBar[i];
  return xyz_to_linear_srgb(float(xyz[0] / norm), float(xyz[1] / norm), float(xyz[2] / norm));
}

// Solve the 3×3 system a·x = b by Cramer's rule; false if singular.
bool solve3(const double a[3][3], const double b[3], double x[3]) {
  auto det = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  double d = det(a);
  if (!(std::abs(d) > 1e-300)) return false;
  for (int k = 0; k < 3; ++k) {
    double m[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = j == k ? b[i] : a[i][j];
    x[k] = det(m) / d;
  }
  return true;
}

}  // namespace

float SigmoidCoeffs::operator()(float lambda) const {
  double x = (double(lambda) - 360.0) / 470.0;
  return float(sigmoid((c0 * x + c1) * x + c2));
}

SigmoidCoeffs fit_sigmoid_rgb(const Rgb& rgb_in, double* residual) {
  Rgb rgb;
  for (int i = 0; i < 3; ++i) {
    if (!(rgb_in[i] >= 0.f && rgb_in[i] <= 1.f))
      fail("reflectance colour must have components in [0, 1], got ", rgb_in[i]);
    rgb[i] = rgb_in[i];
  }
  SigmoidCoeffs c;
  if (rgb[0] == rgb[1] && rgb[1] == rgb[2]) {
    // Constant s = v: S(c2) = v ⇔ c2 = (2v − 1) / (2√(v − v²)).
    double v = rgb[0];
    c.c2 = v <= 0 ? -INFINITY : v >= 1 ? INFINITY : (v - 0.5) / std::sqrt(v * (1 - v));
    if (residual) *residual = 0;
    return c;
  }
  auto err = [&](const SigmoidCoeffs& k, const Rgb& target, double r[3]) {
    Rgb got = sigmoid_rgb(k);
    double e = 0;
    for (int i = 0; i < 3; ++i) {
      r[i] = got[i] - target[i];
      e += r[i] * r[i];
    }
    return e;
  };
  double gray = (rgb[0] + rgb[1] + rgb[2]) / 3.0;
  gray = std::clamp(gray, 1e-3, 1 - 1e-3);
  c.c2 = (gray - 0.5) / std::sqrt(gray * (1 - gray));
  const int kSteps = 8;
  double r[3];
  for (int step = 1; step <= kSteps; ++step) {
    double t = double(step) / kSteps;
    Rgb target;
    for (int i = 0; i < 3; ++i) target[i] = float(gray + t * (rgb[i] - gray));
    double lambda = 1e-3;
    double e = err(c, target, r);
    for (int it = 0; it < 40 && e > 1e-12; ++it) {
      // Jacobian by central differences.
      double jac[3][3];
      for (int k = 0; k < 3; ++k) {
        SigmoidCoeffs p = c, m = c;
        double* pk = k == 0 ? &p.c0 : k == 1 ? &p.c1 : &p.c2;
        double* mk = k == 0 ? &m.c0 : k == 1 ? &m.c1 : &m.c2;
        *pk += 1e-4;
        *mk -= 1e-4;
        double rp[3], rm[3];
        err(p, target, rp);
        err(m, target, rm);
        for (int i = 0; i < 3; ++i) jac[i][k] = (rp[i] - rm[i]) / 2e-4;
      }
      double jtj[3][3], jtr[3];
      for (int a = 0; a < 3; ++a) {
        jtr[a] = 0;
        for (int i = 0; i < 3; ++i) jtr[a] += jac[i][a] * r[i];
        for (int b = 0; b < 3; ++b) {
          jtj[a][b] = 0;
          for (int i = 0; i < 3; ++i) jtj[a][b] += jac[i][a] * jac[i][b];
        }
      }
      bool improved = false;
      for (int tries = 0; tries < 10 && !improved; ++tries) {
        double h[3][3], d[3], neg[3] = {-jtr[0], -jtr[1], -jtr[2]};
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) h[a][b] = jtj[a][b] + (a == b ? lambda * (1 + jtj[a][a]) : 0);
        if (!solve3(h, neg, d)) {
          lambda *= 10;
          continue;
        }
        SigmoidCoeffs n{c.c0 + d[0], c.c1 + d[1], c.c2 + d[2]};
        double rn[3];
        double en = err(n, target, rn);
        if (en < e) {
          c = n;
          e = en;
          for (int i = 0; i < 3; ++i) r[i] = rn[i];
          lambda = std::max(1e-7, lambda * 0.3);
          improved = true;
        } else {
          lambda *= 10;
        }
      }
      if (!improved) break;
    }
  }
  if (residual) *residual = std::max({std::abs(r[0]), std::abs(r[1]), std::abs(r[2])});
  return c;
}

}  // namespace facet::render
