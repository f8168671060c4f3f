// The square-to-disk/hemisphere warps of brdf/sampling.h and the small-angle sine/cosine
// behind them (brdf/util/fast_trig.h): the polynomials against double-precision libm over their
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

// The factored model's lookup angles (compress/factored_model.cpp): atan2 over the whole
// circle, near the axes and the diagonals (the reductions' seams), with tiny components; asin
// on [0, 1] and close to 1, where the reduction's square root takes over. Cephes' polynomials
// are within ~1 ulp; the float reductions add a few roundings: 4e-7 relative is under four
// ulps, and libm's own atan2f is 2.5e-7 off π's neighbourhood.
TEST_CASE("atan2_poly and asin01_poly are within a few float ulps of atan2 and asin") {
  double worst_atan = 0, worst_asin = 0;
  auto check_atan = [&](float y, float x) {
    double e = std::atan2(double(y), double(x));
    double err = std::abs(double(atan2_poly(y, x)) - e);
    worst_atan = std::max(worst_atan, err / std::max(std::abs(e), 1e-30));
  };
  for (int i = 0; i < 200000; ++i) {
    double a = -kPiD + 2 * kPiD * (i + 0.5) / 200000.0;
    for (double r : {1.0, 1e-3, 1e-20, 3e3}) check_atan(float(r * std::sin(a)), float(r * std::cos(a)));
  }
  for (int k = 0; k < 8; ++k) {  // the axes and diagonals, and one float either side
    float c = float(std::cos(k * kPiD / 4)), s = float(std::sin(k * kPiD / 4));
    for (float dy : {-1e-6f, 0.f, 1e-6f}) check_atan(s + dy, c);
  }
  for (float t : {1e-30f, 1e-8f, 0.41421354f, 0.41421357f, 0.41421360f}) check_atan(t, 1.f), check_atan(-1.f, -t);
  CHECK(worst_atan < 4e-7);
  CHECK(atan2_poly(0.f, 0.f) == 0.f);
  CHECK(atan2_poly(0.f, -1.f) == Approx(kPi));
  CHECK(std::isnan(atan2_poly(std::nanf(""), 1.f)));
  CHECK(std::isnan(atan2_poly(1.f, std::nanf(""))));
  for (int i = 0; i <= 200000; ++i) {
    float x = float(i) / 200000.f, near_one = 1.f - float(i) * 6e-8f;
    for (float v : {x, near_one, x * 1e-4f}) {
      double e = std::asin(double(v));
      if (e > 0) worst_asin = std::max(worst_asin, std::abs(double(asin01_poly(v)) - e) / e);
    }
  }
  CHECK(worst_asin < 4e-7);
  CHECK(asin01_poly(0.f) == 0.f);
  CHECK(asin01_poly(1.f) == Approx(kPi / 2));
  CHECK(asin01_poly(1.5f) == asin01_poly(1.f));  // clamped
  CHECK(std::isnan(asin01_poly(std::nanf(""))));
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
