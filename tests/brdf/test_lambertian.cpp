// Lambertian model and the test tools themselves: the chi-square test passes for the right
// pdf and must reject a wrong one; the albedo estimator reproduces the albedo.
#include <catch2/catch.hpp>

#include "brdf/analytic/lambertian.h"
#include "brdf/model_registry.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "support/chi2.h"

using namespace facet;

TEST_CASE("Lambertian sampler matches its pdf (chi-square)") {
  Lambertian l(SpectrumTable::constant(0.8f));
  auto r = test::chi2_test_brdf(l, normalize(Vec3{0.3f, 0.1f, 0.9f}), {});
  INFO(r.message);
  CHECK(r.passed);
  CHECK(r.pdf_integral == Approx(1.0).epsilon(1e-3));
}

TEST_CASE("chi-square test rejects a sampler whose pdf is wrong") {
  // Cosine-weighted samples, but the claimed pdf is uniform over the hemisphere.
  auto r = test::chi2_test([](Vec2 u) { return BrdfSample{sample_cosine_hemisphere(u), 1.f}; },
                           [](const Vec3& w) { return w.z > 0 ? kUniformHemispherePdf : 0.f; });
  INFO(r.message);
  CHECK_FALSE(r.passed);
}

TEST_CASE("gamma_q matches known chi-square survival values") {
  // P(χ²_k > x): k = 2, x = 2 → e^{-1}; k = 10, x = 23.209 → 0.01 (table value).
  CHECK(test::gamma_q(1.0, 1.0) == Approx(std::exp(-1.0)).epsilon(1e-10));
  CHECK(test::gamma_q(5.0, 23.209 / 2) == Approx(0.01).epsilon(1e-3));
}

TEST_CASE("Lambertian albedo and spectral lookup") {
  Lambertian l(SpectrumTable({400.f, 700.f}, {0.2f, 0.8f}));
  Vec3 wi = normalize(Vec3{0.5f, 0, 0.5f});
  auto a = test::directional_albedo(l, wi, 550.f, 20000);
  CHECK(a.mean == Approx(0.5).epsilon(1e-4));  // cosine sampling: zero variance
  CHECK(eval_at(l, wi, Vec3{0, 0, 1}, 400.f) == Approx(0.2f / kPi));
  CHECK(eval_at(l, wi, Vec3{0, 0, 1}, 900.f) == Approx(0.8f / kPi));
  CHECK(eval_at(l, wi, Vec3{0, 0, -1}, 550.f) == 0.f);
  CHECK_THROWS_AS(Lambertian(SpectrumTable::constant(1.5f)), Error);
}

TEST_CASE("model registry rejects unknown models and parameters") {
  CHECK(make_model("lambertian", ModelParams::parse({"albedo=0.3"}, "test")) != nullptr);
  CHECK_THROWS_WITH(make_model("nosuch", {}), Catch::Contains("unknown model"));
  CHECK_THROWS_WITH(make_model("lambertian", ModelParams::parse({"albdo=0.3"}, "test")),
                    Catch::Contains("albdo"));
}
