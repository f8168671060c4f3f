// Lookup and integrals of the CIE tables (see cie.h).
#include "renderer/spectrum/cie.h"

#include <cmath>

namespace facet::render::cie {
namespace {

struct Lerp {
  int i = 0;
  float t = 0;
  bool inside = false;
};

Lerp locate(float lambda) {
  Lerp l;
  if (!(lambda >= kLambdaMin && lambda <= kLambdaMax)) return l;  // also NaN
  float x = (lambda - kLambdaMin) / kStep;
  int i = static_cast<int>(x);
  if (i >= kSamples - 1) i = kSamples - 2;
  l.i = i;
  l.t = x - static_cast<float>(i);
  l.inside = true;
  return l;
}

float at(const float* table, const Lerp& l) {
  return l.inside ? (1 - l.t) * table[l.i] + l.t * table[l.i + 1] : 0.f;
}

// ∫ of the product of two piecewise-linear tables on the same grid: exact per interval,
// h/6·(2·a0·b0 + a0·b1 + a1·b0 + 2·a1·b1).
double product_integral(const float* a, const float* b) {
  double sum = 0;
  for (int i = 0; i + 1 < kSamples; ++i)
    sum += kStep / 6.0 * (2.0 * a[i] * b[i] + a[i] * b[i + 1] + a[i + 1] * b[i] + 2.0 * a[i + 1] * b[i + 1]);
  return sum;
}

}  // namespace

float d65(float lambda) { return at(kD65, locate(lambda)); }

double y_integral() {
  static const double v = [] {
    double sum = 0;
    for (int i = 0; i + 1 < kSamples; ++i) sum += 0.5 * kStep * (kYBar[i] + kYBar[i + 1]);
    return sum;
  }();
  return v;
}

double y_d65_integral() {
  static const double v = product_integral(kYBar, kD65);
  return v;
}

}  // namespace facet::render::cie
