// Environment lights: the lat-long direction convention (φ = atan2(−z, x), θ = acos(y) from
// the top row) and rotation; gray and RGB maps give the same spectrum for white (D65 of the
// texel's luminance); the studio is bright above and dim below; negative or NaN texels are
// errors naming the source.
#include <catch2/catch.hpp>

#include "brdf/util/error.h"
#include "renderer/lights/environment.h"
#include "renderer/lights/studio.h"

using namespace facet;
using namespace facet::render;
using Catch::Contains;

namespace {
Vec3 dir_of(float theta, float phi) {
  return {std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
}
}  // namespace

TEST_CASE("lat-long maps: direction convention, rotation, gray vs RGB") {
  const int w = 16, h = 8;
  Image gray(w, h, 3), rgb(w, h, 3);
  for (auto& v : gray.pixels) v = 0.1f;
  for (size_t p = 0; p < rgb.pixel_count(); ++p) {
    rgb.pixels[3 * p] = 0.2f;
    rgb.pixels[3 * p + 1] = 0.1f;
    rgb.pixels[3 * p + 2] = 0.05f;
  }
  // Texel (x = 4, y = 2): φ ∈ [π/2, 5π/8), θ ∈ [π/4, 3π/8).
  for (int k = 0; k < 3; ++k) gray.at(4, 2)[k] = rgb.at(4, 2)[k] = 3.f;
  LatLongEnvironment eg(gray, 2.f, 0.f, "gray"), ec(rgb, 2.f, 0.f, "rgb"), er(gray, 2.f, 90.f, "rotated");
  Spectrum d65 = Spectrum::d65(1.f);
  SampledSpectrum lambda{400.f, 500.f, 600.f, 700.f}, a, b, c;
  Vec3 d = dir_of(5 * kPi / 16, 9 * kPi / 16);  // the texel's centre
  eg.eval(d, lambda, a);
  ec.eval(d, lambda, b);
  for (int k = 0; k < 4; ++k) {
    CHECK(a[k] == Approx(2.f * 3.f * d65(lambda[k])).epsilon(1e-5));
    CHECK(b[k] == Approx(a[k]).epsilon(1e-4));  // the RGB basis sums to one: white is D65
  }
  // The rotated map shows the texel 90° further in φ.
  er.eval(d, lambda, c);
  CHECK(c[1] == Approx(2.f * 0.1f * d65(500.f)).epsilon(1e-5));
  er.eval(dir_of(5 * kPi / 16, 9 * kPi / 16 + kPi / 2), lambda, c);
  CHECK(c[1] == Approx(a[1]).epsilon(1e-5));
  // The bright texel gets the samples its luminance · sin θ calls for, and sample_eval agrees
  // with eval and pdf.
  int bright = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec2 u{(i % 50 + 0.5f) / 50.f, (i / 50 + 0.5f) / 40.f};
    SampledSpectrum e;
    EnvSample s = eg.sample_eval(u, lambda, e);
    REQUIRE(s.pdf > 0);
    CHECK(s.pdf == Approx(eg.pdf(s.dir)).epsilon(1e-3));
    SampledSpectrum e2;
    eg.eval(s.dir, lambda, e2);
    CHECK(e[2] == Approx(e2[2]).epsilon(1e-4));
    bright += e[1] > 1.f;
  }
  // Its share: 3·sin θ₂ / (3·sin θ₂ + 0.1·(16·Σ_rows sin θ − sin θ₂)) = 2.49 / 10.61 ≈ 23.5%;
  // the u grid is stratified, so the count is within a few of 470.
  CHECK(bright > 440);
  CHECK(bright < 500);
}

TEST_CASE("the studio is bright above and dim below") {
  LatLongEnvironment studio(make_studio_map(), 1.f, 0.f, "studio");
  SampledSpectrum lambda{450.f, 520.f, 580.f, 650.f}, up, down, behind_right;
  studio.eval(normalize(Vec3{0, 1, 0.35f}), lambda, up);
  studio.eval({0, -1, 0}, lambda, down);
  studio.eval(normalize(Vec3{0.85f, 0.25f, -0.6f}), lambda, behind_right);
  CHECK(up[1] > 20 * down[1]);
  CHECK(behind_right[1] > 10 * down[1]);
  CHECK(down[1] > 0.f);
}

TEST_CASE("environment maps with bad texels are errors naming the source") {
  Image img(4, 2, 3);
  img.pixels[5] = -1.f;
  CHECK_THROWS_WITH(LatLongEnvironment(img, 1.f, 0.f, "sky.exr"), Contains("sky.exr") && Contains("pixel (1, 0)"));
  img.pixels[5] = std::nanf("");
  CHECK_THROWS_WITH(LatLongEnvironment(img, 1.f, 0.f, "sky.exr"), Contains("sky.exr"));
  CHECK_THROWS_WITH(load_latlong_environment("/nonexistent/sky.exr", 1.f, 0.f), Contains("sky.exr"));
}
