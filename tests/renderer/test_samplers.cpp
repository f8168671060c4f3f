// Chi-square tests (tests/support/chi2.h: (cos θ, φ) histogram, 10⁶ samples, pooled cells,
// Šidák-corrected α) of every sampler the renderer draws directions from: every analytic
// model in the registry (with default parameters) at several incidences, the diffuse
// material, the environment maps (the studio and a lat-long map with a sharp bright spot),
// the constant environment, and an area light seen from a point (solid-angle density).
#include <catch2/catch.hpp>

#include "brdf/analytic/lambertian.h"
#include "renderer/materials/diffuse.h"
#include "brdf/model_registry.h"
#include "brdf/util/error.h"
#include "renderer/lights/area_light.h"
#include "renderer/lights/environment.h"
#include "renderer/lights/studio.h"
#include "renderer/integrator/rng.h"
#include "support/chi2.h"

using namespace facet;
using namespace facet::render;

TEST_CASE("chi-square: analytic material samplers from the model registry") {
  const Vec3 incidences[] = {normalize(Vec3{0.f, 0.f, 1.f}), normalize(Vec3{0.5f, 0.2f, 0.8f}),
                             normalize(Vec3{0.95f, 0.f, 0.12f})};
  auto models = list_models();
  int tests = int(models.size() * 3);
  int tested = 0;
  for (const auto& info : models) {
    // Every registered model must build from its defaults: one that does not fails the test
    // (it used to be skipped with a warning, so a broken model passed).
    BrdfPtr m;
    try {
      m = make_model(info.name, {});
    } catch (const Error& e) {
      FAIL_CHECK("model " << info.name << " does not build from its default parameters: " << e.what());
      continue;
    }
    REQUIRE(m);
    for (const Vec3& wi : incidences) {
      test::Chi2Options o;
      o.num_tests = tests;
      o.samples = 300000;
      // The default α = 0.1 lobe at 83° spans only a few cells: the pdf integral per cell needs a
      // fine Simpson grid (at the default 12 it is off by ~1 %, which 3·10⁵ samples resolve).
      o.integration_res = 48;
      // glossy's lobe narrows toward grazing: at 83° it is sampled with α = 0.05·cos^0.5 83° =
      // 0.018, which 48 sub-intervals under-integrate by 1.4 % (its own tests use finer cells).
      if (info.name == "glossy") o.integration_res = 128;
      auto r = test::chi2_test_brdf(*m, wi, o);
      INFO(info.name << " wi = (" << wi.x << ", " << wi.y << ", " << wi.z << "): " << r.message);
      CHECK(r.passed);
      ++tested;
    }
  }
  CHECK(tested == tests);  // every model, at every incidence
}

TEST_CASE("chi-square: environment map importance sampling") {
  // The studio map, and a small map with one very bright texel (sharp peak).
  Image spot(32, 16, 3);
  for (auto& v : spot.pixels) v = 0.05f;
  for (int y = 5; y < 7; ++y)
    for (int x = 9; x < 11; ++x)
      for (int k = 0; k < 3; ++k) spot.at(x, y)[k] = 50.f;
  std::vector<Image> maps = {make_studio_map(StudioOptions{128, 64}), spot};
  for (size_t idx = 0; idx < maps.size(); ++idx) {
    LatLongEnvironment env(maps[idx], 1.f, idx == 0 ? 30.f : 0.f, "test map");
    test::Chi2Options o;
    o.num_tests = 2;
    // The density is piecewise constant with jumps at texel edges: φ bins aligned with the
    // texel columns (64 = 2 × 32; the studio map is rotated, so not aligned) and a fine
    // Simpson grid keep the integration error at the jumps well below the sampling noise.
    o.cos_bins = 40;
    o.phi_bins = 64;
    o.integration_res = 48;
    Pcg32 rng(9, idx);  // the texel choice's random numbers; u places the point in the texel
    auto r = test::chi2_test(
        [&](Vec2 u) {
          EnvSample s = env.sample(EnvRandom{rng.next(), rng.next(), rng.uniform(), rng.uniform(), u});
          return BrdfSample{s.dir, s.pdf};
        },
        [&](const Vec3& w) { return env.pdf(w); }, o);
    INFO("map " << idx << ": " << r.message);
    CHECK(r.passed);
    CHECK(r.pdf_integral == Approx(1.0).epsilon(2e-2));
  }
}

TEST_CASE("chi-square: constant environment and an area light seen from a point") {
  ConstantEnvironment env(Spectrum::constant(1.f));
  test::Chi2Options o1;
  o1.num_tests = 2;
  auto r1 = test::chi2_test([&](Vec2 u) { EnvSample s = env.sample(EnvRandom{0, 0, 0, 0, u}); return BrdfSample{s.dir, s.pdf}; },
                            [&](const Vec3& w) { return env.pdf(w); }, o1);
  INFO(r1.message);
  CHECK(r1.passed);

  // A tilted rectangle above the point (0, 0, 0): directions to uniform area samples, with
  // density pdf_area · d² / |cos θ_light|; pdf(w) by intersecting the ray with the rectangle.
  TriangleMesh rect = make_rectangle({0.3f, 0.2f, 1.f}, {0.6f, 0.f, 0.2f}, {0.f, 0.4f, 0.f});
  AreaLight light(&rect, Spectrum::constant(1.f), false);
  Pcg32 rng(5, 7);
  Vec3 c{0.3f, 0.2f, 1.f}, n = normalize(cross(Vec3{0.6f, 0.f, 0.2f}, Vec3{0.f, 0.4f, 0.f}));
  auto sample = [&](Vec2 u) {
    AreaLightSample s = light.sample(rng.uniform(), u);
    float d2 = dot(s.p, s.p);
    Vec3 w = s.p / std::sqrt(d2);
    float cl = std::abs(dot(s.n, w));
    return BrdfSample{w, cl > 0 ? s.pdf_area * d2 / cl : 0.f};
  };
  auto pdf = [&](const Vec3& w) {
    float denom = dot(n, w);
    if (std::abs(denom) < 1e-8f) return 0.f;
    float t = dot(n, c) / denom;
    if (t <= 0) return 0.f;
    Vec3 p = w * t, q = p - c;
    float a = dot(q, Vec3{0.6f, 0.f, 0.2f}) / dot(Vec3{0.6f, 0.f, 0.2f}, Vec3{0.6f, 0.f, 0.2f});
    float b = dot(q, Vec3{0.f, 0.4f, 0.f}) / 0.16f;
    if (std::abs(a) > 1 || std::abs(b) > 1) return 0.f;
    return light.pdf_area() * t * t / std::abs(denom);
  };
  // The density jumps to zero at the rectangle's edges: a fine Simpson grid (64² points per
  // cell) keeps the integration error at the edges below the noise.
  test::Chi2Options o;
  o.cos_bins = 40;
  o.phi_bins = 80;
  o.integration_res = 64;
  o.num_tests = 2;
  auto r2 = test::chi2_test(sample, pdf, o);
  INFO(r2.message);
  CHECK(r2.passed);
}

TEST_CASE("chi-square: the diffuse material as the scene builds it") {
  DiffuseBrdf d(Spectrum::rgb_reflectance({0.8f, 0.35f, 0.1f}), true);
  auto r = test::chi2_test_brdf(d, normalize(Vec3{-0.3f, 0.6f, 0.2f}), {});
  INFO(r.message);
  CHECK(r.passed);
  // Its albedo is the reflectance (cosine sampling: every sample weighs ρ exactly).
  auto a = test::directional_albedo(d, normalize(Vec3{0.2f, 0.1f, 0.9f}), 600.f, 1000);
  CHECK(a.mean == Approx(d.reflectance(600.f)).epsilon(1e-5));
  CHECK(d.reflectance(300.f) == d.reflectance(360.f));  // constant beyond the table
  CHECK_THROWS_AS(DiffuseBrdf(Spectrum::constant(1.2f), false), Error);
}
