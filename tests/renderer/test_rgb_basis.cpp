// facet's one RGB upsampling (rgb_basis, brdf/spectrum.h; the table from tools/make_rgb_basis):
// non-negative curves that sum to one at every wavelength; sRGB → spectrum → sRGB under D65
// round trips for primaries, secondaries, grays and random colours; rgb_from_spectrum inverts
// it; scene colours, emissions and environment texels use it.
// "sRGB under D65" is the renderer's: XYZ = ∫ CMF·s·D65 / ∫ ȳ·D65 with the 5 nm tables
// interpolated linearly (what the film's estimate converges to), then the REFERENCES.md §6
// matrix. Computed exactly here: the basis lives on the tables' own nodes, so on each 5 nm
// interval CMF × D65 × s is a product of three linear functions, a cubic, which Simpson's
// rule integrates exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/spectrum.h"
#include "renderer/lights/environment.h"
#include "renderer/spectrum/cie.h"
#include "renderer/spectrum/color.h"
#include "renderer/spectrum/spectrum_curve.h"

using namespace facet;
using namespace facet::render;

namespace {

/// Linear sRGB under D65 of a reflectance s that is linear between the CIE nodes (exact).
Rgb srgb_under_d65(const std::function<double(double)>& s) {
  double xyz[3] = {0, 0, 0}, norm = 0;
  const float* cmf[3] = {cie::kXBar, cie::kYBar, cie::kZBar};
  for (int i = 0; i + 1 < cie::kSamples; ++i) {
    double l0 = cie::kLambdaMin + cie::kStep * i;
    auto at = [&](const float* t, double u) { return (1 - u) * t[i] + u * t[i + 1]; };
    for (double u : {0.0, 0.5, 1.0}) {
      double w = cie::kStep / 6.0 * (u == 0.5 ? 4.0 : 1.0), d = at(cie::kD65, u), v = s(l0 + cie::kStep * u);
      for (int c = 0; c < 3; ++c) xyz[c] += w * at(cmf[c], u) * d * v;
      norm += w * at(cie::kYBar, u) * d;
    }
  }
  return xyz_to_linear_srgb(float(xyz[0] / norm), float(xyz[1] / norm), float(xyz[2] / norm));
}

double upsampled(const Rgb& c, double lambda) {
  float b[3];
  rgb_basis(float(lambda), b);
  return double(c[0]) * b[0] + double(c[1]) * b[1] + double(c[2]) * b[2];
}

std::vector<Rgb> test_colours() {
  std::vector<Rgb> c{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1},
                     {0, 0, 0}, {0.18f, 0.18f, 0.18f}, {0.5f, 0.5f, 0.5f}, {1, 1, 1}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 1000; ++i) c.push_back({u(rng), u(rng), u(rng)});
  return c;
}

}  // namespace

TEST_CASE("rgb_basis: non-negative and a partition of unity at every wavelength") {
  // The nodes sum to one to 3.4e-8 (three floats rounded once each); interpolating adds two
  // roundings of ~6e-8 each: 3e-7 bounds it. Beyond 360–830 nm, and for NaN, the end values.
  double worst = 0;
  for (double l = 300; l <= 1100; l += 0.25) {
    float b[3];
    rgb_basis(float(l), b);
    INFO("lambda " << l);
    REQUIRE((b[0] >= 0.f && b[1] >= 0.f && b[2] >= 0.f));
    worst = std::max(worst, std::abs(double(b[0]) + b[1] + b[2] - 1.0));
  }
  INFO("largest |sum - 1| " << worst);
  CHECK(worst < 3e-7);
  float lo[3], nan[3], hi[3], far[3];
  rgb_basis(360.f, lo);
  rgb_basis(std::nanf(""), nan);
  rgb_basis(830.f, hi);
  rgb_basis(5000.f, far);
  for (int k = 0; k < 3; ++k) {
    CHECK(nan[k] == lo[k]);
    CHECK(far[k] == hi[k]);
  }
  // Each curve is its primary where the others vanish: red beyond 625 nm, green at 530–555 nm.
  CHECK(hi[0] == 1.f);
  float g[3];
  rgb_basis(540.f, g);
  CHECK(g[1] == 1.f);
}

TEST_CASE("rgb_basis: sRGB -> spectrum -> sRGB under D65 round trips, every spectrum in [0, 1]") {
  // The basis is made (tools/make_rgb_basis) so that each curve has the colour W_k·e_k, W the
  // tables' white: the renderer's round trip is c → W ∘ c. Tolerances: the table holds floats
  // (relative rounding 6e-8) and the colour weights through the sRGB matrix sum to at most 5.3
  // in absolute value, so ≤ 3e-7 per unit of colour, the float XYZ → sRGB conversion as much
  // again, the solver's 4e-9 (measured 3.5e-7): 1e-6. Against c
  // itself W adds |W − 1| ≤ 9.5e-5: 1e-4. (The logistic basis this replaced erred by up to
  // 0.15: red came back as (0.92, 0.10, −0.03).)
  Rgb white = srgb_under_d65([](double) { return 1.0; });
  for (int k = 0; k < 3; ++k) CHECK(std::abs(white[k] - 1.f) < 1e-4f);
  double worst_w = 0, worst_c = 0, worst_measure = 0;
  std::vector<float> nodes(kRgbNodes);
  for (const Rgb& c : test_colours()) {
    Rgb got = srgb_under_d65([&](double l) { return upsampled(c, l); });
    for (int i = 0; i < kRgbNodes; ++i) nodes[size_t(i)] = float(upsampled(c, rgb_node_lambda(i)));
    float measured[3];
    rgb_from_spectrum(nodes, measured);
    for (int k = 0; k < 3; ++k) {
      worst_w = std::max(worst_w, std::abs(double(got[k]) - double(white[k]) * c[k]));
      worst_c = std::max(worst_c, std::abs(double(got[k]) - c[k]));
      worst_measure = std::max(worst_measure, std::abs(double(measured[k]) - c[k]));
    }
    float lo = std::min({c[0], c[1], c[2]}), hi = std::max({c[0], c[1], c[2]});
    for (double l = 360; l <= 830; l += 2.5) {
      double v = upsampled(c, l);
      INFO("colour " << c[0] << " " << c[1] << " " << c[2] << " at " << l << " nm: " << v);
      REQUIRE(v >= 0.0);
      REQUIRE(v <= 1.0 + 3e-7);
      REQUIRE(v >= lo * (1 - 3e-7) - 1e-12);  // a convex combination of the channels
      REQUIRE(v <= hi * (1 + 3e-7) + 1e-12);
    }
  }
  INFO("largest error against W*c " << worst_w << ", against c " << worst_c << ", rgb_from_spectrum " << worst_measure);
  CHECK(worst_w < 1e-6);
  CHECK(worst_c < 1e-4);
  CHECK(worst_measure < 1e-6);
  // Gray stays flat: (g, g, g) is g at every wavelength.
  for (double l = 360; l <= 830; l += 1) CHECK(upsampled({0.3f, 0.3f, 0.3f}, l) == Approx(0.3).epsilon(3e-7));
}

TEST_CASE("scene colours, emissions and environment texels use the one RGB upsampling") {
  const Rgb c{0.8f, 0.35f, 0.1f};
  Spectrum refl = Spectrum::rgb_reflectance(c), emit = Spectrum::rgb_illuminant(c, 2.f), d65 = Spectrum::d65(1.f);
  Image img(4, 2, 3);
  for (size_t p = 0; p < img.pixel_count(); ++p)
    for (int k = 0; k < 3; ++k) img.pixels[3 * p + k] = c[size_t(k)];
  LatLongEnvironment env(img, 2.f, 0.f, "test");
  SampledSpectrum lambda;
  for (int k = 0; k < kWavelengths; ++k) lambda[k] = 400.f + 97.f * k;
  SampledSpectrum radiance = env.radiance(Vec3{0, 1, 0}, lambda);
  for (int k = 0; k < kWavelengths; ++k) {
    double s = upsampled(c, lambda[k]);
    CHECK(refl(lambda[k]) == Approx(s).epsilon(1e-6));
    CHECK(emit(lambda[k]) == Approx(2 * s * d65(lambda[k])).epsilon(1e-6));
    CHECK(radiance[k] == Approx(2 * s * d65(lambda[k])).epsilon(1e-6));
  }
  // An emission renders as its colour too (D65 of luminance 1 times the reflectance).
  Rgb e = srgb_under_d65([&](double l) { return upsampled(c, l); });
  for (int k = 0; k < 3; ++k) CHECK(e[k] == Approx(c[k]).margin(1e-4));
  CHECK_THROWS(Spectrum::rgb_reflectance({1.2f, 0.f, 0.f}));
  CHECK_THROWS(Spectrum::rgb_illuminant({-1.f, 0.f, 0.f}));
}
