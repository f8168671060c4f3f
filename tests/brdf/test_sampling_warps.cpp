// The square-to-disk/hemisphere warps of brdf/sampling.h and the small-angle sine/cosine
// behind them (brdf/util/fast_trig.h): the polynomial against double-precision libm over its
// whole range, and the concentric disk against its defining formula (Shirley & Chiu 1997) on a
// grid that crosses every wedge boundary, so that the branch-free selection picks the right
// wedge everywhere.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/sampling.h"
#include "brdf/util/fast_trig.h"

using namespace facet;

TEST_CASE("sincos_quarter is within a few float ulps of sin and cos on [-pi/4, pi/4]") {
  double worst = 0;
  for (int i = -100000; i <= 100000; ++i) {
    float a = float(i) / 100000.f * 0.25f * kPi;
    float s, c;
    sincos_quarter(a, s, c);
    worst = std::max({worst, std::abs(s - std::sin(double(a))), std::abs(c - std::cos(double(a)))});
  }
  // Cephes' polynomials are accurate to ~1 ulp of values ≤ 1 (6e-8); float evaluation adds a
  // few roundings: 2e-7 is three ulps of 1.
  CHECK(worst < 2e-7);
}

TEST_CASE("the concentric disk matches its defining formula in every wedge") {
  double worst = 0;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j) {
      Vec2 u{float(i) / 400.f, float(j) / 400.f};
      Vec2 d = sample_concentric_disk(u);
      double ox = 2.0 * u.x - 1, oy = 2.0 * u.y - 1, r, theta;
      if (ox == 0 && oy == 0) {
        r = 0;
        theta = 0;
      } else if (std::abs(ox) > std::abs(oy)) {
        r = ox;
        theta = kPiD / 4 * (oy / ox);
      } else {
        r = oy;
        theta = kPiD / 2 - kPiD / 4 * (ox / oy);
      }
      worst = std::max({worst, std::abs(d.x - r * std::cos(theta)), std::abs(d.y - r * std::sin(theta))});
      CHECK(d.x * d.x + d.y * d.y <= 1.f + 1e-6f);
    }
  CHECK(worst < 5e-7);  // float arithmetic on values ≤ 1: a few ulps
  // Cosine-weighted directions stay unit and in the upper hemisphere.
  for (float ux : {0.f, 0.25f, 0.5f, 0.999f})
    for (float uy : {0.f, 0.5f, 0.999f}) {
      Vec3 w = sample_cosine_hemisphere({ux, uy});
      CHECK(w.z >= 0.f);
      CHECK(std::abs(length(w) - 1.f) < 1e-6f);
    }
}
