// Microfacet building blocks and every analytic model's sampler and symmetry: Fresnel
// closed forms, NDF and visible-normal normalisation (which ties each Λ to its D), the
// sample-vs-pdf chi-square test at several incidences (near-grazing included) and
// roughnesses, the near-mirror α = 0.001 sampler, reciprocity, and finiteness at θ = 89.99°.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/analytic/fresnel.h"
#include "brdf/analytic/microfacet.h"
#include "brdf/analytic/microfacet_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "support/chi2.h"

using namespace facet;

namespace {

BrdfPtr model(const std::string& name, std::vector<std::string> kv = {}) {
  return make_model(name, ModelParams::parse(kv, "test"));
}

const char* kMicrofacetModels[] = {"ggx_conductor", "beckmann_conductor", "ggx_dielectric",
                                   "beckmann_dielectric"};

// ∫ f(h) dωh over the upper hemisphere, θ = (π/2)·t² to resolve narrow lobes near the pole;
// midpoint rule in t and φ.
template <typename F>
double integrate_hemisphere(F f, int nt = 1200, int np = 360) {
  double sum = 0;
  for (int i = 0; i < nt; ++i) {
    double t = (i + 0.5) / nt, theta = kPiD / 2 * t * t, dtheta = kPiD * t / nt;
    for (int j = 0; j < np; ++j) {
      double phi = 2 * kPiD * (j + 0.5) / np;
      Vec3 h = spherical_direction(float(theta), float(phi));
      sum += f(h) * std::sin(theta) * dtheta * (2 * kPiD / np);
    }
  }
  return sum;
}

}  // namespace

TEST_CASE("Fresnel: closed forms at normal and grazing incidence") {
  // Normal incidence: R = ((n−1)² + k²)/((n+1)² + k²).
  for (auto [n, k] : {std::pair{0.2, 3.0}, {1.5, 0.0}, {2.5, 0.5}}) {
    double r0 = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
    CHECK(fresnel_conductor(1.0, n, k) == Approx(r0).epsilon(1e-12));
    CHECK(fresnel_conductor(0.0, n, k) == Approx(1.0).epsilon(1e-12));
  }
  // k = 0 conductor is the dielectric.
  for (double c : {0.05, 0.3, 0.7, 1.0})
    CHECK(fresnel_conductor(c, 1.5, 0.0) == Approx(fresnel_dielectric(c, 1.5)).epsilon(1e-12));
  // Brewster angle: r_p = 0, so R = r_s²/2 there (tan θB = n).
  double cb = std::cos(std::atan(1.5)), sb = std::sin(std::atan(1.5));
  double ct = std::sqrt(1 - sb * sb / 2.25);
  double rs = (cb - 1.5 * ct) / (cb + 1.5 * ct);
  CHECK(fresnel_dielectric(cb, 1.5) == Approx(0.5 * rs * rs).epsilon(1e-12));
  CHECK(fresnel_dielectric(0.1, 1 / 1.5) == 1.0);  // total internal reflection
}

TEST_CASE("Metal tables give the known colours") {
  auto f = [](const char* metal, float lambda) {
    auto ior = metal_ior(metal);
    return fresnel_conductor(1.0, ior.eta(lambda), ior.k(lambda));
  };
  CHECK(f("gold", 650) > 0.9);
  CHECK(f("gold", 450) < 0.45);        // gold absorbs blue: yellow
  CHECK(f("copper", 450) < f("copper", 650) - 0.3);
  CHECK(f("silver", 550) > 0.95);
  CHECK(f("aluminium", 550) > 0.9);
  CHECK(f("aluminium", 826) < f("aluminium", 550));  // the interband dip near 800 nm
  CHECK_THROWS_WITH(metal_ior("unobtainium"), Catch::Contains("unobtainium"));
}

TEST_CASE("NDF and visible normals are normalised (GGX, Beckmann, anisotropic)") {
  // ∫ D cos θh dωh = 1 and ∫ G1(wi) max(0, wi·h) D(h)/cos θi dωh = 1; the second holds only
  // if Λ is the Smith Λ of this very D. Quadrature error of the t²-mapped midpoint grid:
  // < 1e-4 for these lobes (checked by halving the grid); tolerance 1e-3.
  for (NdfKind kind : {NdfKind::Ggx, NdfKind::Beckmann})
    for (auto [ax, ay] : {std::pair{0.05f, 0.05f}, {0.3f, 0.1f}, {1.0f, 0.5f}, {0.2f, 1.0f}}) {
      MicrofacetDistribution d(kind, ax, ay);
      double nd = integrate_hemisphere([&](const Vec3& h) { return d.D(h) * h.z; });
      INFO("kind " << int(kind) << " alpha " << ax << "," << ay);
      CHECK(nd == Approx(1.0).epsilon(1e-3));
      for (float th : {0.f, 0.7f, 1.4f}) {
        Vec3 wi = spherical_direction(th, 0.6f);
        double vn = integrate_hemisphere([&](const Vec3& h) {
          return d.G1(wi) * std::max(0.f, dot(wi, h)) * d.D(h) / wi.z;
        });
        INFO("theta_i " << th);
        CHECK(vn == Approx(1.0).epsilon(1e-3));
      }
    }
}

// 4 models × 3 roughnesses × 3 incidences + the Morpho below share α = 1% (Šidák).
static void chi2_microfacet(const char* name) {
  const int kTests = 4 * 3 * 3 + 3;
  for (float a : {0.05f, 0.3f, 1.0f})
    for (float th_deg : {5.f, 45.f, 85.f}) {
      auto m = model(name, {str("alpha_x=", a), str("alpha_y=", 0.5f * a)});
      // Near-normal incidence with the narrowest lobe puts it at the pole, where the
      // harness's (cos θ, φ) cells squeeze θ so much that Simpson's rule needs 256
      // sub-intervals per cell (seconds per test): that case is the [slow] test below; the
      // default suite tests α = 0.05 at 20° instead.
      if (a < 0.1f && th_deg < 10.f) th_deg = 20.f;
      Vec3 wi = spherical_direction(th_deg * kPi / 180, 0.5f);
      test::Chi2Options opt;
      opt.samples = 400000;
      opt.cos_bins = 40;
      opt.phi_bins = 80;
      opt.num_tests = kTests;
      // The harness integrates the pdf over each cell by Simpson's rule with 12 sub-intervals;
      // an α = 0.05 lobe spans only a few of them, so use 64, on coarser cells (the lobe still
      // spans several) except near the horizon, where it is squeezed in θ.
      if (a < 0.1f) {
        opt.integration_res = 64;
        if (th_deg < 60.f) {
          opt.cos_bins = 20;
          opt.phi_bins = 40;
        }
      }
      auto r = test::chi2_test_brdf(*m, wi, opt);
      INFO(name << " alpha " << a << " theta_i " << th_deg << ": " << r.message);
      CHECK(r.passed);
      // The pdf integrates to the fraction of samples that stay above the horizon.
      CHECK(r.pdf_integral == Approx(r.valid_fraction).margin(5e-3));
    }
}

TEST_CASE("GGX conductor sampler matches its pdf (chi-square)") { chi2_microfacet("ggx_conductor"); }
TEST_CASE("Beckmann conductor sampler matches its pdf (chi-square)") {
  chi2_microfacet("beckmann_conductor");
}
TEST_CASE("GGX dielectric sampler matches its pdf (chi-square)") { chi2_microfacet("ggx_dielectric"); }
TEST_CASE("Beckmann dielectric sampler matches its pdf (chi-square)") {
  chi2_microfacet("beckmann_dielectric");
}

TEST_CASE("Narrow microfacet lobes at near-normal incidence match their pdf", "[slow]") {
  for (const char* name : kMicrofacetModels) {
    auto m = model(name, {"alpha_x=0.05", "alpha_y=0.025"});
    test::Chi2Options opt;
    opt.samples = 1000000;
    opt.cos_bins = 40;
    opt.phi_bins = 80;
    opt.integration_res = 256;
    opt.num_tests = 4;
    auto r = test::chi2_test_brdf(*m, spherical_direction(5 * kPi / 180, 0.5f), opt);
    INFO(name << ": " << r.message);
    CHECK(r.passed);
  }
}

TEST_CASE("Morpho sampler matches its pdf (chi-square)") {
  auto m = model("morpho");
  for (float th_deg : {5.f, 45.f, 85.f}) {
    test::Chi2Options opt;
    opt.samples = 400000;
    opt.cos_bins = 40;
    opt.phi_bins = 80;
    opt.num_tests = 4 * 3 * 3 + 3;
    auto r = test::chi2_test_brdf(*m, spherical_direction(th_deg * kPi / 180, 1.0f), opt);
    INFO("theta_i " << th_deg << ": " << r.message);
    CHECK(r.passed);
  }
}

TEST_CASE("Near-mirror alpha = 0.001: finite samples, positive pdf, albedo = F") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.f, 0x1.fffffep-1f);
  for (const char* name : {"ggx_conductor", "beckmann_conductor"})
    for (float th_deg : {0.f, 30.f, 60.f, 85.f}) {
      auto m = model(name, {"alpha=0.001", "metal=perfect"});
      Vec3 wi = spherical_direction(th_deg * kPi / 180, 0.3f);
      int ok = 0;
      for (int i = 0; i < 2000; ++i) {
        BrdfSample s = m->sample(wi, {u(rng), u(rng)});
        if (!(s.pdf > 0)) continue;
        ++ok;
        REQUIRE(std::isfinite(s.wo.x + s.wo.y + s.wo.z));
        REQUIRE(std::isfinite(s.pdf));
        REQUIRE(m->pdf(wi, s.wo) > 0);
        REQUIRE(std::isfinite(eval_at(*m, wi, s.wo, 550)));
      }
      CHECK(ok > 1900);  // only samples reflected below the horizon may fail
      // With F = 1 the albedo is E[G2/G1] (GGX) or E[G2 (wi·h)/(cos θi h.z)] (Beckmann):
      // within 1e-2 of 1 for α = 0.001 up to 85° (Λ ∝ α·tan θ = 0.011 at 85°).
      auto a = test::directional_albedo(*m, wi, 550, 20000);
      INFO(name << " theta " << th_deg << " albedo " << a.mean << " +- " << a.std_error);
      CHECK(std::isfinite(a.mean));
      CHECK(a.mean == Approx(1.0).margin(1e-2));
      CHECK(a.mean <= 1 + 3 * a.std_error + 1e-6);
    }
}

TEST_CASE("Every analytic model is reciprocal") {
  // Tolerance: h = normalize(wi + wo) is bitwise symmetric, the G2 denominator sums the same
  // three float terms in another order, and F is evaluated at wi·h vs wo·h, which differ by a
  // few float ulps (~1e-7); F varies by at most ~10× that relatively (interference fringes of
  // the Morpho stack included). Relative 1e-4 leaves room for the float rounding of a product
  // of ~10 factors while failing any real asymmetry (e.g. G1(wi) in place of G2).
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<std::pair<std::string, std::vector<std::string>>> models = {
      {"lambertian", {}}, {"morpho", {}}, {"morpho", {"base_albedo=0.5", "ridge_ratio=2"}}};
  for (const char* name : kMicrofacetModels)
    for (const char* a : {"alpha=0.05", "alpha=0.3", "alpha=1"})
      models.push_back({name, {a, "alpha_y=0.2"}});
  for (const auto& [name, kv] : models) {
    auto m = model(name, kv);
    for (int i = 0; i < 2000; ++i) {
      Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)});
      Vec3 wo = sample_uniform_hemisphere({u(rng), u(rng)});
      for (float l : {380.f, 455.f, 610.f, 950.f}) {
        float a = eval_at(*m, wi, wo, l), b = eval_at(*m, wo, wi, l);
        INFO(name << " lambda " << l << " fr " << a << " vs " << b);
        REQUIRE(std::abs(a - b) <= 1e-4f * std::max(a, b) + 1e-30f);
      }
    }
  }
}

TEST_CASE("Finite and non-negative at theta = 89.99 deg and alpha from 0.001 to 1") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.f, 0x1.fffffep-1f);
  const float graze = 89.99f * kPi / 180;
  std::vector<std::pair<std::string, std::vector<std::string>>> models = {{"morpho", {}}};
  for (const char* name : kMicrofacetModels)
    for (const char* a : {"alpha=0.001", "alpha=0.01", "alpha=0.1", "alpha=1"}) {
      models.push_back({name, {a}});
      models.push_back({name, {a, "alpha_y=0.001"}});
    }
  for (const auto& [name, kv] : models) {
    auto m = model(name, kv);
    for (float phi : {0.f, 0.8f, kPi / 2, 2.5f}) {
      Vec3 wi = spherical_direction(graze, phi);
      std::vector<Vec3> wos = {Vec3{-wi.x, -wi.y, wi.z}, wi, spherical_direction(graze, phi + 1.f),
                               Vec3{0, 0, 1}};
      for (int i = 0; i < 200; ++i) {
        BrdfSample s = m->sample(wi, {u(rng), u(rng)});
        if (s.pdf > 0) wos.push_back(s.wo);
        REQUIRE(std::isfinite(s.pdf));
        REQUIRE(s.pdf >= 0);
        wos.push_back(sample_uniform_hemisphere({u(rng), u(rng)}));
      }
      for (const Vec3& wo : wos)
        for (float l : {360.f, 550.f, 1000.f}) {
          float f1 = eval_at(*m, wi, wo, l), f2 = eval_at(*m, wo, wi, l);
          float p1 = m->pdf(wi, wo), p2 = m->pdf(wo, wi);
          INFO(name << " wo " << wo.x << "," << wo.y << "," << wo.z);
          REQUIRE(std::isfinite(f1));
          REQUIRE(f1 >= 0);
          REQUIRE(std::isfinite(f2));
          REQUIRE(f2 >= 0);
          REQUIRE(std::isfinite(p1));
          REQUIRE(p1 >= 0);
          REQUIRE(std::isfinite(p2));
          REQUIRE(p2 >= 0);
        }
    }
  }
}

TEST_CASE("Plastic: reciprocal, sampler matches its pdf, Fresnel rise at grazing") {
  auto m = model("plastic", {"alpha=0.3", "albedo=0.5"});
  for (float ti : {10.f, 50.f, 85.f})
    for (float to : {20.f, 70.f, 89.f}) {
      Vec3 wi = spherical_direction(ti * kPi / 180, 0.3f), wo = spherical_direction(to * kPi / 180, 2.5f);
      CHECK(eval_at(*m, wi, wo, 550.f) == Approx(eval_at(*m, wo, wi, 550.f)).epsilon(1e-5));
    }
  for (float th : {20.f, 60.f, 85.f}) {
    test::Chi2Options opt;
    opt.samples = 400000;
    opt.num_tests = 3;
    auto r = test::chi2_test_brdf(*m, spherical_direction(th * kPi / 180, 0.5f), opt);
    INFO("theta_i " << th << ": " << r.message);
    CHECK(r.passed);
  }
  // The coat's mirror peak grows toward grazing (Fresnel), the base's share falls.
  auto sharp = model("plastic", {"alpha=0.02", "albedo=0.5"});
  auto mirror = [&](float deg) {
    Vec3 wi = spherical_direction(deg * kPi / 180, 0.f), wo{-wi.x, -wi.y, wi.z};
    return eval_at(*sharp, wi, wo, 550.f) * wi.z * wi.z;  // D·F·G2/4: the Fresnel rise shows
  };
  CHECK(mirror(80.f) > 3 * mirror(10.f));
}

TEST_CASE("Model registry: names, parameters, errors") {
  for (const auto& info : list_models()) {
    auto m = make_model(info.name, {});
    CHECK(m != nullptr);
    CHECK(!info.summary.empty());
  }
  CHECK(list_models().size() == 9);
  CHECK_THROWS_WITH(model("plastic", {"ior=0.9"}), Catch::Contains("ior"));
  CHECK_THROWS_WITH(model("plastic", {"albedo=1.5"}), Catch::Contains("albedo"));
  CHECK_THROWS_WITH(model("ggx_conductor", {"metal=gold", "eta=1"}), Catch::Contains("either"));
  CHECK_THROWS_WITH(model("ggx_conductor", {"alpha=0"}), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(model("ggx_dielectric", {"metal=gold"}), Catch::Contains("metal"));
  CHECK_THROWS_WITH(model("morpho", {"layers=0"}), Catch::Contains("layers"));
  CHECK_THROWS_WITH(model("morpho", {"alpha=0.1"}), Catch::Contains("alpha"));
  auto g = model("ggx_conductor", {"alpha_x=0.2", "alpha_y=0.05"});
  CHECK(g->ndf(Vec3{0, 0, 1}).has_value());
  CHECK(*g->ndf(Vec3{0, 0, 1}) == Approx(1 / (kPi * 0.2 * 0.05)).epsilon(1e-5));
  CHECK_FALSE(model("lambertian")->ndf(Vec3{0, 0, 1}).has_value());
}
