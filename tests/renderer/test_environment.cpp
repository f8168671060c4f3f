// Environment lights: the lat-long direction convention (φ = atan2(−z, x), θ = acos(y) from
// the top row) and rotation; the texel found from a direction is the one sampled; gray and RGB maps give the same spectrum for white (D65 of the
// texel's luminance); the studio is bright above and dim below; negative or NaN texels are
// errors naming the source.
#include <catch2/catch.hpp>

#include <tuple>

#include "brdf/util/error.h"
#include "renderer/integrator/rng.h"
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
  a = eg.radiance(d, lambda);
  b = ec.radiance(d, lambda);
  for (int k = 0; k < 4; ++k) {
    CHECK(a[k] == Approx(2.f * 3.f * d65(lambda[k])).epsilon(1e-5));
    CHECK(b[k] == Approx(a[k]).epsilon(1e-4));  // the RGB basis sums to one: white is D65
  }
  // The rotated map shows the texel 90° further in φ.
  c = er.radiance(d, lambda);
  CHECK(c[1] == Approx(2.f * 0.1f * d65(500.f)).epsilon(1e-5));
  c = er.radiance(dir_of(5 * kPi / 16, 9 * kPi / 16 + kPi / 2), lambda);
  CHECK(c[1] == Approx(a[1]).epsilon(1e-5));
  // The bright texel gets the samples its luminance × solid angle calls for, and sample_eval
  // agrees with eval and pdf.
  EnvSpectra spectra;
  eg.bind(lambda, spectra);
  Pcg32 rng(3, 5);
  const int n = 20000;
  int bright = 0;
  for (int i = 0; i < n; ++i) {
    EnvRandom u{rng.next(), rng.next(), rng.uniform(), rng.uniform(), rng.uniform2()};
    SampledSpectrum e, e2;
    EnvSample s = eg.sample_eval(u, spectra, e);
    REQUIRE(s.pdf > 0);
    CHECK(s.pdf == eg.pdf(s.dir));  // the same texel, found from the direction
    eg.eval(s.dir, spectra, e2);
    CHECK(e[2] == e2[2]);
    bright += e[1] > 1.f;
  }
  // Its share: 3·Ω₂ / (3·Ω₂ + 0.1·(4π − Ω₂)) with Ω₂ = (cos π/4 − cos 3π/8)·2π/16 the texel's
  // solid angle; the count is binomial: within 5 standard deviations.
  double omega = (std::cos(kPiD / 4) - std::cos(3 * kPiD / 8)) * 2 * kPiD / 16;
  double share = 3 * omega / (3 * omega + 0.1 * (4 * kPiD - omega));
  CHECK(std::abs(bright - n * share) < 5 * std::sqrt(n * share * (1 - share)));
}

TEST_CASE("lat-long texel lookup agrees with the sampler at every texel edge") {
  // Directions just inside each edge of every texel of a map with a rotation find that texel
  // (the fast atan2/acos estimates are settled against the edge tables the sampler uses).
  for (auto [w, h, rot] : {std::tuple{64, 32, 0.f}, std::tuple{257, 129, 37.5f}, std::tuple{4096, 2048, -200.f}}) {
    Image img(w, h, 3);
    for (auto& v : img.pixels) v = 1.f;
    LatLongEnvironment env(img, 1.f, rot, "map");
    Pcg32 rng(11, uint64_t(w));
    int wrong = 0, tried = 0, skipped = 0;
    for (int i = 0; i < 20000; ++i) {
      uint32_t texel = rng.next() % uint32_t(w * h);
      uint32_t tx = texel % uint32_t(w), ty = texel / uint32_t(w);
      // Points at u ∈ {0.01, 0.5, 0.99}² of the texel, in double precision, then rounded to
      // the float direction the renderer would hold. Near the poles cos θ changes by less
      // than float resolution across 1 % of a row: such points (closer to a row edge than
      // 4 float ulps of cos θ) cannot be placed by any float lookup and are skipped.
      for (double ux : {0.01, 0.5, 0.99})
        for (double uy : {0.01, 0.5, 0.99}) {
          double phi = (tx + ux) / w * 2 * kPiD + rot * kPiD / 180, theta = kPiD * (ty + uy) / h;
          double z = std::cos(theta), z0 = std::cos(kPiD * ty / h), z1 = std::cos(kPiD * (ty + 1) / h);
          if (std::min(z0 - z, z - z1) < 4 * 0x1p-24) {
            ++skipped;
            continue;
          }
          Vec3 d{float(std::sin(theta) * std::cos(phi)), float(z), float(-std::sin(theta) * std::sin(phi))};
          ++tried;
          wrong += env.texel_of(d) != texel;
        }
    }
    CHECK(skipped < tried / 20);
    INFO(w << "×" << h << " rotated " << rot << "°: " << wrong << " of " << tried << " directions in the wrong texel");
    CHECK(wrong == 0);
  }
}

TEST_CASE("the studio is bright above and dim below") {
  LatLongEnvironment studio(make_studio_map(), 1.f, 0.f, "studio");
  SampledSpectrum lambda{450.f, 520.f, 580.f, 650.f}, up, down, behind_right;
  up = studio.radiance(normalize(Vec3{0, 1, 0.35f}), lambda);
  down = studio.radiance({0, -1, 0}, lambda);
  behind_right = studio.radiance(normalize(Vec3{0.85f, 0.25f, -0.6f}), lambda);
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
