// The renderer's combined BRDF calls (brdf.h): eval_pdf() against eval() and pdf(), and
// sample_eval() against sample() and eval() of the sampled direction — for every material kind
// the path tracer meets: RGL files (spectral and RGB, isotropic, anisotropic with each φi
// reduction), which compute both from one table inversion (eval_pdf) or from the sample's own
// table position (sample_eval); the factored model; the scene's diffuse material; every
// analytic model of the registry. Directions from normal incidence to 0.1° above the horizon.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl_test_tables.h"
#include "compress/factored_model.h"
#include "compress/presets.h"
#include "renderer/materials/diffuse.h"

using namespace facet;

namespace {

const float kLambda[4] = {412.f, 503.f, 587.f, 671.f};

// wi over the upper hemisphere with cos θ uniform, plus a share at grazing (θ up to 89.9°).
Vec3 random_wi(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  float z = i % 5 == 0 ? 1e-3f + 0.02f * u(rng) : std::max(1e-3f, u(rng));
  float phi = 2 * kPi * u(rng), s = std::sqrt(std::max(0.f, 1 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// eval_pdf must do what eval() then pdf() do, by the same arithmetic: equal to float rounding
// (a few ulps: the compiler may contract the two call paths' products differently).
void check_eval_pdf(const Brdf& b, const Vec3& wi, const Vec3& wo) {
  float f[4], g[4];
  float p = b.eval_pdf(wi, wo, kLambda, f);
  b.eval(wi, wo, kLambda, g);
  REQUIRE(p == Approx(b.pdf(wi, wo)).epsilon(1e-5).margin(1e-30));
  for (int k = 0; k < 4; ++k) REQUIRE(f[k] == Approx(g[k]).epsilon(1e-5).margin(1e-30));
}

// sample_eval must draw what sample() draws, with the same pdf, and f of that direction.
// `f_eps`: how closely f may follow eval(wi, wo) (1e-5: the same arithmetic; RGL: see below).
void check_sample_eval(const Brdf& b, const Vec3& wi, Vec2 u, float f_eps) {
  float f[4] = {-1, -1, -1, -1}, g[4];
  BrdfSample s = b.sample_eval(wi, u, kLambda, f);
  BrdfSample r = b.sample(wi, u);
  REQUIRE(s.pdf == Approx(r.pdf).epsilon(1e-5).margin(1e-30));
  if (!(s.pdf > 0)) return;
  REQUIRE(s.wo.x == Approx(r.wo.x).margin(1e-6));
  REQUIRE(s.wo.y == Approx(r.wo.y).margin(1e-6));
  REQUIRE(s.wo.z == Approx(r.wo.z).margin(1e-6));
  b.eval(wi, s.wo, kLambda, g);
  for (int k = 0; k < 4; ++k) {
    INFO("wi " << wi.x << " " << wi.y << " " << wi.z << ", wo " << s.wo.x << " " << s.wo.y << " " << s.wo.z);
    REQUIRE(f[k] >= 0.f);
    REQUIRE(f[k] == Approx(g[k]).epsilon(f_eps).margin(1e-30));
  }
}

void check_all(const Brdf& b, float f_eps, uint64_t seed, int n = 3000) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < n; ++i) {
    Vec3 wi = random_wi(rng, i), wo = random_wi(rng, i + 1);
    check_eval_pdf(b, wi, wo);
    check_sample_eval(b, wi, {u(rng), u(rng)}, f_eps);
  }
  // Below the horizon both calls give zero (f and pdf), as eval() and pdf() do.
  float f[4];
  CHECK(b.eval_pdf({0.f, 0.6f, -0.8f}, {0.f, 0.f, 1.f}, kLambda, f) == b.pdf({0.f, 0.6f, -0.8f}, {0.f, 0.f, 1.f}));
}

}  // namespace

TEST_CASE("eval_pdf and sample_eval of RGL files equal eval, pdf and sample", "[brdf]") {
  struct Case {
    const char* name;
    bool rgb;
    int n_phi, reduction;
  };
  for (const Case& c : {Case{"spectral isotropic", false, 1, 1}, Case{"spectral isotropic 2 phi_i", false, 2, 1},
                        Case{"spectral anisotropic", false, 5, 1}, Case{"spectral anisotropic r2", false, 5, 2},
                        Case{"spectral anisotropic r4", false, 5, 4}, Case{"RGB isotropic", true, 1, 1},
                        Case{"RGB anisotropic r2", true, 5, 2}}) {
    SECTION(c.name) {
      test::RandomTablesSpec spec;
      spec.rgb = c.rgb;
      spec.n_phi = c.n_phi;
      spec.reduction = c.reduction;
      RglBrdf b(test::random_rgl_tables(spec, 17), "random");
      // sample_eval reads the values at the table position the sample came from; eval() finds
      // it again by inverting the vndf warp at wo's half vector, a float round trip good to a
      // few 1e-5 of the unit square (the Warp2D round-trip test), so f follows the bilinear
      // tables' slope over that distance: the same 2e-3 that pdf() is held to against
      // sample()'s density in the RGL sampling test — except where the half vector is within
      // 0.01 rad of the pole, whose square-map Jacobian ∝ u³ amplifies the rounding (skipped
      // there, as that test does).
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<float> u(0.f, 1.f);
      int checked = 0;
      for (int i = 0; i < 3000; ++i) {
        Vec3 wi = random_wi(rng, i), wo = random_wi(rng, i + 1);
        check_eval_pdf(b, wi, wo);
        Vec2 uu{u(rng), u(rng)};
        BrdfSample s = b.sample(wi, uu);
        if (s.pdf > 0 && theta_of(normalize(wi + s.wo)) < 0.01f) continue;
        check_sample_eval(b, wi, uu, 2e-3f);
        checked += s.pdf > 0;
      }
      // Many samples of these random tables leave below the horizon (a fifth of the wi are
      // grazing); at least 600 of the 3000 must have been compared (930-2900 here).
      CHECK(checked > 600);
    }
  }
}

TEST_CASE("eval_pdf and sample_eval of the factored model, the diffuse material and every analytic model", "[brdf]") {
  SECTION("factored model, anisotropic G") {
    compress::FactoredModel m;
    m.grid = compress::make_grid(16, 8, 12, 1, 10, true, 4);
    m.wavelengths = {450.f, 550.f, 650.f};
    for (int b = 0; b < 3; ++b) {
      compress::BandTables t;
      t.rho_d = 0.05f * (b + 1);
      t.rho_s = 0.6f;
      for (int i = 0; i < m.grid.theta_h.n; ++i)
        for (int j = 0; j < m.grid.phi_h.n; ++j) {
          double th = m.grid.theta_h.node(i), w = 0.2 * (1 + 0.5 * std::cos(2 * m.grid.phi_h.node(j)));
          t.D.push_back(float(std::exp(-th * th / (w * w)) / (w * w)));
        }
      for (int i = 0; i < m.grid.theta_d.n; ++i) t.F.push_back(1.f + 0.05f * i);
      for (int i = 0; i < m.grid.g.n; ++i)
        for (int k = 0; k < m.grid.g_phi.n; ++k)
          t.G.push_back(i + 1 == m.grid.g.n ? 0.f : float(std::cos(m.grid.g.node(i))) * (1.f - 0.05f * k));
      m.bands.push_back(t);
    }
    compress::FactoredBrdf b(m);
    check_all(b, 1e-5f, 5);
  }
  SECTION("diffuse") {
    render::DiffuseBrdf b(render::Spectrum::constant(0.7f), false);
    check_all(b, 1e-5f, 6);
  }
  for (const ModelInfo& info : list_models()) {
    SECTION(info.name) {
      BrdfPtr b = make_model(info.name, ModelParams());
      check_all(*b, 1e-5f, 7, 500);
    }
  }
}
