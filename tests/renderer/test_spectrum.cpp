// Spectral conventions: the CIE tables integrate to the published values, an equal-energy
// spectrum has chromaticity (1/3, 1/3), D65 maps to sRGB white, the hero-wavelength sampler
// is unbiased over the visible and over custom ranges, and emitters are normalised to their
// luminance. (RGB upsampling: test_rgb_basis.cpp.)
#include <catch2/catch.hpp>

#include <random>

#include "renderer/film/spectral_film.h"
#include "renderer/spectrum/cie.h"
#include "renderer/spectrum/color.h"
#include "renderer/spectrum/spectrum_curve.h"
#include "renderer/spectrum/wavelengths.h"

using namespace facet;
using namespace facet::render;

TEST_CASE("CIE 1931 tables integrate to the published values") {
  // REFERENCES.md §6: ∫ȳ = 106.856895 (1 nm table); the 5 nm table's trapezoid sum agrees to
  // well within the difference between the two tabulations (~1e-5 relative).
  CHECK(cie::y_integral() == Approx(106.856895).epsilon(1e-4));
  CHECK(cie::cmf(555.f).y == Approx(1.0f));
  CHECK(cie::cmf(357.f).x == 0.f);
  CHECK(cie::cmf(831.f).z == 0.f);
  CHECK(cie::cmf(std::nanf("")).y == 0.f);
  CHECK(cie::d65(560.f) == Approx(100.f));
}

TEST_CASE("an equal-energy spectrum has chromaticity (1/3, 1/3)") {
  auto xyz = spectrum_to_xyz([](float) { return 1.f; });
  double sum = xyz[0] + xyz[1] + xyz[2];
  // The CIE 1931 functions have equal integrals to ~1e-4 relative (CIE 15 table sums
  // 21.3714 / 21.3711 / 21.3715 at 5 nm); chromaticity within 1e-4 of 1/3.
  CHECK(xyz[1] == Approx(1.0).epsilon(1e-7));  // float table vs double sum
  CHECK(xyz[0] / sum == Approx(1.0 / 3).margin(1e-4));
  CHECK(xyz[1] / sum == Approx(1.0 / 3).margin(1e-4));
}

TEST_CASE("D65 of luminance 1 is sRGB white") {
  Spectrum d65 = Spectrum::d65(1.f);
  // luminance() integrates by the trapezoid rule; the normalisation uses the exact integral
  // of the product of the two interpolated tables (what the renderer converges to): they
  // differ by O(h²) on the 5 nm grid, 4e-5 here.
  CHECK(d65.luminance() == Approx(1.f).epsilon(1e-4));
  auto xyz = spectrum_to_xyz([&](float l) { return d65(l); });
  Rgb rgb = xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  // The sRGB matrix is defined for the D65 white point with 4-digit chromaticities; the
  // tabulated D65 lands within 2e-3 of (1, 1, 1).
  for (float c : rgb) CHECK(c == Approx(1.f).margin(2e-3));
}

TEST_CASE("black bodies and RGB illuminants are normalised to their luminance") {
  CHECK(Spectrum::blackbody(2700.f, 3.f).luminance() == Approx(3.f).epsilon(1e-4));
  CHECK(Spectrum::blackbody(6500.f).luminance() == Approx(1.f).epsilon(1e-4));
  // A white sRGB illuminant is D65 (luminance = scale).
  CHECK(Spectrum::rgb_illuminant({1, 1, 1}, 2.f).luminance() == Approx(2.f).epsilon(1e-4));
  CHECK_THROWS(Spectrum::blackbody(-5.f));
}

namespace {
// Monte-Carlo ∫ f over the sampler's range with 4 hero wavelengths per sample; returns mean
// and standard error.
std::pair<double, double> integrate(const WavelengthSampler& ws, const std::function<double(float)>& f, int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    SampledSpectrum l, p;
    ws.sample(u(rng), l, p);
    double est = 0;
    for (int k = 0; k < kWavelengths; ++k) est += f(l[k]) / p[k] / kWavelengths;
    sum += est;
    sum2 += est * est;
  }
  double mean = sum / n, var = (sum2 / n - mean * mean) / (n - 1);
  return {mean, std::sqrt(std::max(0.0, var))};
}
}  // namespace

TEST_CASE("the hero-wavelength sampler is unbiased") {
  SECTION("visible-range importance sampling, [360, 830] nm") {
    WavelengthSampler ws(360.f, 830.f);
    REQUIRE(ws.visible_importance());
    // The pdf integrates to 1 over the range (midpoint rule at 0.01 nm: error ≪ 1e-5).
    double total = 0;
    for (double l = 360.005; l < 830; l += 0.01) total += ws.pdf(float(l)) * 0.01;
    CHECK(total == Approx(1.0).epsilon(1e-4));
    // The tabulated density follows the analytic one. The widest segment (at 830 nm, where
    // pdf = 2.3e-4/nm) is (1/1024)/2.3e-4 ≈ 4.2 nm wide, and |d ln pdf/dλ| ≤ 0.0144 nm⁻¹
    // there: the density changes by ≤ 6 % across a segment, so the segment's constant is
    // within 3.5 % of the analytic value anywhere in it, and — the mean of a smooth density
    // over a segment of width w differs from its middle value by ~ (w·d ln pdf/dλ)²/24 —
    // within 0.1 % at its middle (u at the middle of a segment samples its middle).
    auto analytic = [](double l) {
      double c = std::cosh(0.0072 * (l - 538));
      return 0.0039398042 / (c * c);
    };
    for (double l = 361; l < 830; l += 7) CHECK(ws.pdf(float(l)) == Approx(analytic(l)).epsilon(0.035));
    for (int i = 0; i < 1024; i += 31) {
      float l = ws.sample_one((i + 0.5f) / 1024);
      CHECK(ws.pdf(l) == Approx(analytic(l)).epsilon(1e-3));
    }
    // Every sample's density is pdf() at its wavelength.
    std::mt19937 g(7);
    for (int i = 0; i < 1000; ++i) {
      SampledSpectrum l, p;
      ws.sample(std::uniform_real_distribution<float>(0.f, 1.f)(g), l, p);
      for (int k = 0; k < kWavelengths; ++k) {
        CHECK(l[k] >= 360.f);
        CHECK(l[k] <= 830.f);
        CHECK(p[k] == ws.pdf(l[k]));
      }
    }
    // ∫ȳ dλ against the tabulated value: |error| < 5 standard errors (a 5.7e-7 chance of a
    // false failure for a normal estimate), plus the float rounding of the sampler.
    auto [mean, se] = integrate(ws, [](float l) { return cie::cmf(l).y; }, 200000);
    CHECK(std::abs(mean - cie::y_integral()) < 5 * se + 1e-3);
    CHECK(se < 0.01 * cie::y_integral());  // the importance function does reduce variance
    // A spectrum with weight near the ends (where the pdf is smallest): λ² over the range.
    auto [m2, se2] = integrate(ws, [](float l) { return double(l) * l * 1e-6; }, 200000);
    double exact = (std::pow(830.0, 3) - std::pow(360.0, 3)) / 3 * 1e-6;
    CHECK(std::abs(m2 - exact) < 5 * se2 + 1e-3);
  }
  SECTION("uniform sampling over a custom range") {
    WavelengthSampler ws(450.f, 650.f);
    REQUIRE_FALSE(ws.visible_importance());
    CHECK(ws.pdf(500.f) == Approx(1.f / 200.f));
    CHECK(ws.pdf(449.f) == 0.f);
    auto [mean, se] = integrate(ws, [](float l) { return std::sin(l / 50.0) + 2; }, 100000);
    double exact = -50 * (std::cos(650 / 50.0) - std::cos(450 / 50.0)) + 2 * 200;
    CHECK(std::abs(mean - exact) < 5 * se + 1e-3);
    for (float u : {0.f, 0.25f, 0.999999f}) {
      float l = ws.sample_one(u);
      CHECK(l >= 450.f);
      CHECK(l <= 650.f);
    }
  }
  CHECK_THROWS(WavelengthSampler(600.f, 500.f));
}

TEST_CASE("sample_to_srgb of an equal-energy spectrum converges to its XYZ") {
  // Per-sample estimator averaged over many wavelength samples equals the exact XYZ → sRGB.
  WavelengthSampler ws;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  double acc[3] = {0, 0, 0}, acc2[3] = {0, 0, 0};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    SampledSpectrum l, p, L;
    ws.sample(u(rng), l, p);
    L.fill(1.f);
    Rgb c = sample_to_srgb(L, l, p);
    for (int k = 0; k < 3; ++k) {
      acc[k] += c[k];
      acc2[k] += double(c[k]) * c[k];
    }
  }
  auto xyz = spectrum_to_xyz([](float) { return 1.f; });
  Rgb exact = xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  for (int k = 0; k < 3; ++k) {
    double mean = acc[k] / n, se = std::sqrt((acc2[k] / n - mean * mean) / (n - 1));
    CHECK(std::abs(mean - exact[k]) < 5 * se + 1e-4);
  }
}

