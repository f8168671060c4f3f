// The two stand-ins for measured materials (brdf/analytic/glossy.h, tilted_conductor.h):
//  - glossy: its defining property — at the mirror direction the peak grows ≥ 10³ and its
//    half-width in θh narrows ≥ 2x from θi = 0 to 85° (a surface looks smoother at grazing,
//    Beckmann–Kirchhoff / Harvey–Shack) —, q = 0 reduces to the plastic model, reciprocity,
//    non-negativity and finiteness up to 89.9°, directional albedo ≤ 1 (Monte Carlo with the
//    sampler, and a quadrature at grazing, where the coat's normalisation N trims the lobe's
//    excess), the sampler against its pdf (chi-square);
//  - tilted_conductor: the NDF's normalisation and the projected-area identity its Smith G1
//    is built on, the broken φ → φ + π symmetry, reciprocity, finiteness, albedo ≤ 1, the
//    sampler (both branches) against its pdf;
//  - virtual acquisition of both at the small preset (glossy also to MERL), read back; a
//    reduction 2 or 4 refused for the model without that symmetry.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/analytic/glossy.h"
#include "brdf/analytic/tilted_conductor.h"
#include "brdf/angles.h"
#include "brdf/merl/merl_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "rgl_test_models.h"
#include "support/chi2.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

BrdfPtr model(const std::string& name, std::vector<std::string> kv = {}) {
  return make_model(name, ModelParams::parse(kv, "test"));
}

Vec3 deg_dir(float theta_deg, float phi) { return spherical_direction(theta_deg * kPi / 180, phi); }

/// fr(wi, wo) at 550 nm with wi at θi (φi = 0) and wo = reflect(wi, h), h at angle θh from the
/// normal (the mirror configuration's half vector) in the azimuth φh; 0 below the horizon.
double fr_around_mirror(const Brdf& m, float theta_i_deg, double theta_h, double phi_h) {
  Vec3 wi = deg_dir(theta_i_deg, 0.f);
  Vec3 h = spherical_direction(float(theta_h), float(phi_h));
  Vec3 wo = normalize(reflect(wi, h));
  return wo.z > 0 ? eval_at(m, wi, wo, 550.f) : 0.0;
}

/// The θh (radians) at which fr falls to half its mirror value, at fixed wi, h moving in the
/// azimuth φh: steps of 1e-4 rad to the first one below half, then bisection.
double half_width(const Brdf& m, float theta_i_deg, double phi_h) {
  double peak = fr_around_mirror(m, theta_i_deg, 0, 0), lo = 0, hi = 0;
  while (fr_around_mirror(m, theta_i_deg, hi, phi_h) > 0.5 * peak) {
    lo = hi;
    hi += 1e-4;
    REQUIRE(hi < 1.0);
  }
  for (int it = 0; it < 40; ++it) {
    double mid = 0.5 * (lo + hi);
    (fr_around_mirror(m, theta_i_deg, mid, phi_h) > 0.5 * peak ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// ∫ f(h) dωh over the upper hemisphere, θ = (π/2)·t² (fine near the pole); midpoint rule.
template <typename F>
double integrate_hemisphere(F f, int nt = 800, int np = 720) {
  double sum = 0;
  for (int i = 0; i < nt; ++i) {
    double t = (i + 0.5) / nt, theta = kPiD / 2 * t * t, dtheta = kPiD * t / nt;
    for (int j = 0; j < np; ++j) {
      double phi = 2 * kPiD * (j + 0.5) / np;
      sum += f(spherical_direction(float(theta), float(phi))) * std::sin(theta) * dtheta * (2 * kPiD / np);
    }
  }
  return sum;
}

/// Reciprocity, non-negativity and finiteness (pdf included) at random pairs, at grazing
/// incidences up to 89.9° with their mirror directions and sampled directions.
void check_pairs(const Brdf& m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 0x1.fffffep-1f);
  // Reciprocity: glossy's α and F and tilted's F take the symmetric (wi·h + wo·h)/2, so only
  // the order of the G2 denominator's float terms differs (~1e-7); 1e-5 relative.
  for (int i = 0; i < 3000; ++i) {
    Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)}), wo = sample_uniform_hemisphere({u(rng), u(rng)});
    if (i % 3 == 0) wo = normalize(Vec3{-wi.x, -wi.y, wi.z} + 0.05f * wo);  // near the peak
    for (float l : {400.f, 550.f, 700.f}) {
      float a = eval_at(m, wi, wo, l), b = eval_at(m, wo, wi, l);
      INFO(m.describe() << " lambda " << l << ": fr " << a << " vs " << b);
      REQUIRE(std::isfinite(a));
      REQUIRE(a >= 0);
      REQUIRE(std::abs(a - b) <= 1e-5f * std::max(a, b) + 1e-30f);
    }
  }
  for (float th : {80.f, 89.f, 89.9f})
    for (float phi : {0.f, 0.8f, kPi / 2, kPi, 4.f}) {
      Vec3 wi = deg_dir(th, phi);
      std::vector<Vec3> wos = {Vec3{-wi.x, -wi.y, wi.z}, wi, deg_dir(th, phi + 1.f), Vec3{0, 0, 1},
                               deg_dir(89.9f, phi + kPi)};
      for (int i = 0; i < 300; ++i) {
        BrdfSample s = m.sample(wi, {u(rng), u(rng)});
        REQUIRE(std::isfinite(s.pdf));
        REQUIRE(s.pdf >= 0);
        if (s.pdf > 0) {
          REQUIRE(std::isfinite(s.wo.x + s.wo.y + s.wo.z));
          REQUIRE(s.wo.z > 0);
          wos.push_back(s.wo);
        }
        wos.push_back(sample_uniform_hemisphere({u(rng), u(rng)}));
      }
      for (const Vec3& wo : wos) {
        float f1 = eval_at(m, wi, wo, 550.f), f2 = eval_at(m, wo, wi, 550.f);
        float p1 = m.pdf(wi, wo), p2 = m.pdf(wo, wi);
        INFO(m.describe() << " theta_i " << th << " wo " << wo.x << "," << wo.y << "," << wo.z);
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

/// Directional albedo ≤ 1 within 3 standard errors of its Monte-Carlo estimate (the model's
/// own sampler, 4000 samples) over incidences, azimuths and wavelengths; returns the largest.
double worst_albedo(const Brdf& m, const std::vector<float>& phis, const std::vector<float>& lambdas) {
  double worst = 0;
  for (float th : {0.f, 30.f, 60.f, 80.f, 89.f})
    for (float phi : phis)
      for (float l : lambdas) {
        auto a = test::directional_albedo(m, deg_dir(th, phi), l, 4000);
        INFO(m.describe() << " theta " << th << " phi " << phi << " lambda " << l << ": " << a.mean
                          << " +- " << a.std_error);
        REQUIRE(std::isfinite(a.mean));
        REQUIRE(a.mean <= 1 + 3 * a.std_error + 1e-6);
        worst = std::max(worst, a.mean);
      }
  return worst;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// glossy

TEST_CASE("glossy: the mirror peak grows >= 1e3 and narrows >= 2x from 0 to 85 deg") {
  auto m = model("glossy");  // the defaults: alpha = 0.05, narrowing_exp = 0.5, ior = 1.5
  double p0 = fr_around_mirror(*m, 0.f, 0, 0), p85 = fr_around_mirror(*m, 85.f, 0, 0);
  // Half-width with h moving across the plane of incidence (wo stays above the horizon
  // there) and within it toward wi (wo rises from the horizon).
  double w0 = half_width(*m, 0.f, kPiD / 2), w85 = half_width(*m, 85.f, kPiD / 2);
  double w0_in = half_width(*m, 0.f, 0.0), w85_in = half_width(*m, 85.f, 0.0);
  INFO("peak " << p0 << " -> " << p85 << " (x" << p85 / p0 << "); half-width across " << w0 << " -> " << w85
               << " rad (/" << w0 / w85 << "), within the plane " << w0_in << " -> " << w85_in << " rad (/"
               << w0_in / w85_in << ")");
  CHECK(p85 / p0 >= 1e3);
  CHECK(w0 / w85 >= 2);
  CHECK(w0_in / w85_in >= 2);
  // The growth is monotone along the way, and so is the narrowing.
  double prev_p = p0, prev_w = w0;
  for (float th : {20.f, 40.f, 60.f, 75.f, 85.f}) {
    double p = fr_around_mirror(*m, th, 0, 0), w = half_width(*m, th, kPiD / 2);
    INFO("theta_i " << th << ": peak " << p << " half-width " << w);
    CHECK(p > prev_p);
    CHECK(w < prev_w);
    prev_p = p, prev_w = w;
  }
  // Without the narrowing (q = 0) the same lobe keeps its width: the narrowing is the model's
  // doing, not the projection's.
  auto flat = model("glossy", {"narrowing_exp=0"});
  double r = half_width(*flat, 0.f, kPiD / 2) / half_width(*flat, 85.f, kPiD / 2);
  INFO("q = 0: half-width ratio " << r);
  CHECK(r == Approx(1.0).margin(0.15));
  // The roughness law itself.
  auto* g = dynamic_cast<const GlossyBrdf*>(m.get());
  REQUIRE(g);
  CHECK(g->alpha_at(1.f) == Approx(0.05f));
  CHECK(g->alpha_at(0.25f) == Approx(0.025f));
}

TEST_CASE("glossy: narrowing_exp = 0 is the plastic model (where N = 1)") {
  auto g = model("glossy", {"narrowing_exp=0", "alpha=0.2", "albedo=0.6", "ior=1.6"});
  auto p = model("plastic", {"alpha=0.2", "albedo=0.6", "ior=1.6"});
  auto* gg = dynamic_cast<const GlossyBrdf*>(g.get());
  REQUIRE(gg);
  for (float c = 0.001f; c <= 1.f; c += 0.01f) REQUIRE(gg->coat_norm(c) == 1.f);  // this lobe loses energy
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 500; ++i) {
    Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)}), wo = sample_uniform_hemisphere({u(rng), u(rng)});
    // F at (wi·h + wo·h)/2 against plastic's wi·h: equal to a few float ulps
    CHECK(eval_at(*g, wi, wo, 550.f) == Approx(eval_at(*p, wi, wo, 550.f)).epsilon(1e-5));
    CHECK(g->pdf(wi, wo) == Approx(p->pdf(wi, wo)).epsilon(1e-5));
  }
}

TEST_CASE("glossy: reciprocal, non-negative and finite up to 89.9 deg") {
  for (auto kv : {std::vector<std::string>{}, {"alpha=0.3", "narrowing_exp=1"}, {"alpha=0.001"},
                  {"alpha=1", "narrowing_exp=4", "albedo=0.2,0.9", "wavelengths=400,700"}}) {
    auto m = model("glossy", kv);
    check_pairs(*m, 17);
  }
}

TEST_CASE("glossy: directional albedo <= 1") {
  // albedo = 1, the brightest base: its share is (1 − F(cos θi)) exactly (the coat's diffuse
  // transmission sums to η²(1 − F̄int)), the coat's at most F; single scattering loses a little.
  for (const char* a : {"alpha=0.01", "alpha=0.05", "alpha=0.3", "alpha=1"})
    for (const char* q : {"narrowing_exp=0.5", "narrowing_exp=2"}) {
      auto m = model("glossy", {a, q, "albedo=1"});
      double worst = worst_albedo(*m, {0.f, 1.1f}, {400.f, 550.f, 700.f});
      if (std::string(a) == "alpha=0.05") CHECK(worst > 0.9);  // not vacuous
    }
  auto def = model("glossy");
  double w = worst_albedo(*def, {0.f}, {550.f});
  CHECK(w > 0.55);
}

TEST_CASE("glossy: at grazing the coat's normalisation N keeps the albedo <= 1 (quadrature)") {
  // Without N the coat alone would reflect more than F(cos θi) toward grazing (the rougher side
  // of the lobe, where cos θd is larger, fattens its tails: +38 % at 89.9° for the defaults,
  // +90 % for alpha = 0.3, q = 1). A quadrature over half vectors (eval() only, independent of
  // the sampler and of N's own quadrature): θh = (π/2)t², 1500 × 600 midpoints, whose error
  // here is < 2e-3 (against 3000 × 1080). albedo = 1, the brightest base.
  auto albedo = [](const Brdf& m, float theta_deg) {
    Vec3 wi = deg_dir(theta_deg, 0.f);
    const int nt = 1500, np = 600;
    double sum = 0;
    for (int i = 0; i < nt; ++i) {
      double t = (i + 0.5) / nt, th = kPiD / 2 * t * t, dth = kPiD * t / nt;
      for (int j = 0; j < np; ++j) {
        Vec3 h = spherical_direction(float(th), float(2 * kPiD * (j + 0.5) / np));
        float c = dot(wi, h);
        if (c <= 0) continue;
        Vec3 wo = normalize(reflect(wi, h));
        if (wo.z <= 0) continue;
        sum += eval_at(m, wi, wo, 550.f) * wo.z * 4 * c * std::sin(th) * dth * (2 * kPiD / np);
      }
    }
    return sum;
  };
  for (auto kv : {std::vector<std::string>{"albedo=1"}, {"albedo=1", "alpha=0.3", "narrowing_exp=1"}}) {
    auto m = model("glossy", kv);
    auto* g = dynamic_cast<const GlossyBrdf*>(m.get());
    REQUIRE(g);
    for (float th : {85.f, 88.f, 89.5f, 89.9f}) {
      double a = albedo(*m, th);
      INFO(m->describe() << " theta " << th << ": albedo " << a << ", N " << g->coat_norm(std::cos(th * kPi / 180)));
      CHECK(a <= 1 + 2e-3);
      CHECK(a > 0.85);  // and not by darkening it much: N trims the excess (+ its margin)
    }
    CHECK(g->coat_norm(std::cos(89.9f * kPi / 180)) > 1.3);  // the excess is there to trim
  }
}

TEST_CASE("glossy: sampler matches its pdf (chi-square)") {
  struct Case {
    std::vector<std::string> kv;
    float theta_deg;
  };
  // Near-normal incidence puts the default's narrow lobe at the pole, where the harness's
  // (cos θ, φ) cells squeeze θ (see test_analytic_microfacet.cpp): 20° instead of 5°.
  std::vector<Case> cases = {{{}, 20.f},         {{}, 50.f},         {{}, 80.f},
                             {{"alpha=0.3", "narrowing_exp=1"}, 5.f},
                             {{"alpha=0.3", "narrowing_exp=1"}, 45.f},
                             {{"alpha=0.3", "narrowing_exp=1"}, 85.f}};
  for (const auto& c : cases) {
    auto m = model("glossy", c.kv);
    test::Chi2Options opt;
    opt.samples = 400000;
    opt.num_tests = int(cases.size());
    bool narrow = c.kv.empty();
    opt.cos_bins = narrow && c.theta_deg < 60.f ? 20 : 40;
    opt.phi_bins = narrow && c.theta_deg < 60.f ? 40 : 80;
    // The sampled lobe at 85° is narrow for the rough case too (α(85°) = 0.3·cos 85° = 0.026).
    opt.integration_res = 64;
    auto r = test::chi2_test_brdf(*m, deg_dir(c.theta_deg, 0.5f), opt);
    INFO(m->describe() << " theta_i " << c.theta_deg << ": " << r.message);
    CHECK(r.passed);
    CHECK(r.pdf_integral == Approx(r.valid_fraction).margin(5e-3));
  }
}

TEST_CASE("glossy: parameter errors name the parameter") {
  CHECK_THROWS_WITH(model("glossy", {"ior=1"}), Catch::Contains("ior"));
  CHECK_THROWS_WITH(model("glossy", {"alpha=0"}), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(model("glossy", {"narrowing_exp=-1"}), Catch::Contains("narrowing_exp"));
  CHECK_THROWS_WITH(model("glossy", {"albedo=1.2"}), Catch::Contains("albedo"));
  CHECK_THROWS_WITH(model("glossy", {"alpha_x=0.1"}), Catch::Contains("alpha_x"));
}

// ---------------------------------------------------------------------------------------------
// tilted_conductor

TEST_CASE("tilted_conductor: NDF normalised, Smith G1 conserves projected area") {
  for (auto [kv, tilt] : {std::pair{std::vector<std::string>{}, 15.f},
                          {{"alpha=0.5", "tilt_deg=30"}, 30.f},
                          {{"alpha_x=0.1", "alpha_y=0.3", "tilt_deg=40"}, 40.f}}) {
    auto m = model("tilted_conductor", kv);
    auto* t = dynamic_cast<const TiltedConductorBrdf*>(m.get());
    REQUIRE(t);
    INFO(t->describe());
    // ∫ D cos θh dω = 1 and the facets' mean normal leans toward +x by about the tilt; the
    // risers' area m_x is the facets' ∫ D h.x, so that the mean normal of the whole is ẑ.
    // Quadrature error of the grid: < 2e-4 (halving it); tolerance 1e-3.
    double nz = integrate_hemisphere([&](const Vec3& h) { return t->D(h) * h.z; });
    double nx = integrate_hemisphere([&](const Vec3& h) { return t->D(h) * h.x; });
    double ny = integrate_hemisphere([&](const Vec3& h) { return t->D(h) * h.y; });
    CHECK(nz == Approx(1.0).epsilon(1e-3));
    CHECK(nx == Approx(t->riser_area()).epsilon(1e-3));
    CHECK(std::abs(ny) < 1e-4);
    CHECK(std::atan2(nx, nz) * 180 / kPiD == Approx(tilt).margin(0.2 * tilt));
    // Σ(w) = ∫ D max(0, w·h) dω + m_x max(0, −w.x) (what G1 = cos θ / Σ divides by), and
    // Σ ≥ cos θ so that G1 ≤ 1.
    for (float th : {0.f, 40.f, 75.f, 88.f, 90.f})
      for (float phi : {0.f, 1.f, kPi / 2, 2.5f, kPi}) {
        Vec3 w = deg_dir(th, phi);
        w.z = std::max(w.z, 0.f);
        double s = integrate_hemisphere([&](const Vec3& h) { return t->D(h) * std::max(0.f, dot(w, h)); }) +
                   t->riser_area() * std::max(0.f, -w.x);
        INFO("theta " << th << " phi " << phi);
        CHECK(t->projected_area(w) == Approx(s).epsilon(2e-3));
        CHECK(t->projected_area(w) >= w.z * (1 - 1e-6f));
      }
  }
}

TEST_CASE("tilted_conductor: fr(phi) != fr(phi + pi)") {
  auto m = model("tilted_conductor");  // alpha = 0.15, tilt 15° toward +x, gold
  // wi at 30° on the +x side reflects off the mean facet (15°) into the normal; rotated by π
  // about the normal the same pair needs facets 15° on the −x side, 30° from the mean.
  auto ratio = [&](Vec3 wi, Vec3 wo) {
    Vec3 wi2{-wi.x, -wi.y, wi.z}, wo2{-wo.x, -wo.y, wo.z};
    return eval_at(*m, wi, wo, 550.f) / eval_at(*m, wi2, wo2, 550.f);
  };
  double r = ratio(deg_dir(30.f, 0.f), Vec3{0, 0, 1});
  // and a pair off the plane of the tilt
  double r2 = ratio(deg_dir(45.f, 0.6f), deg_dir(20.f, kPi + 0.2f));
  INFO("fr(phi)/fr(phi+pi): " << r << " at (30 deg, 0) -> normal; " << r2 << " at (45, 0.6) -> (20, pi+0.2)");
  CHECK(r > 10);
  CHECK(std::abs(std::log(r2)) > std::log(1.5));
  // The symmetry it keeps: the mirror y -> -y (the tilt lies in the xz plane).
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 200; ++i) {
    Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)}), wo = sample_uniform_hemisphere({u(rng), u(rng)});
    CHECK(eval_at(*m, wi, wo, 600.f) ==
          Approx(eval_at(*m, {wi.x, -wi.y, wi.z}, {wo.x, -wo.y, wo.z}, 600.f)).epsilon(1e-4));
  }
  // tilt 0 restores the φ → φ + π symmetry
  auto flat = model("tilted_conductor", {"tilt_deg=0"});
  Vec3 wi = deg_dir(30.f, 0.f), wo{0, 0, 1};
  CHECK(eval_at(*flat, wi, wo, 550.f) == Approx(eval_at(*flat, {-wi.x, -wi.y, wi.z}, wo, 550.f)).epsilon(1e-5));
}

TEST_CASE("tilted_conductor: reciprocal, non-negative and finite up to 89.9 deg") {
  for (auto kv : {std::vector<std::string>{}, {"alpha=0.02", "tilt_deg=30"},
                  {"alpha_x=0.5", "alpha_y=0.1", "tilt_deg=45", "metal=copper"}, {"alpha=1", "tilt_deg=5"}}) {
    auto m = model("tilted_conductor", kv);
    check_pairs(*m, 23);
  }
}

TEST_CASE("tilted_conductor: directional albedo <= 1") {
  // F = 1 (perfect): what is left is single scattering with the risers dark; gold at its
  // bands. Azimuths on both sides of the tilt: +x (facing the facets), −x (facing the risers).
  for (const char* metal : {"metal=perfect", "metal=gold"})
    for (const char* a : {"alpha=0.05", "alpha=0.15", "alpha=0.5"})
      for (const char* tilt : {"tilt_deg=15", "tilt_deg=35"}) {
        auto m = model("tilted_conductor", {metal, a, tilt});
        double worst = worst_albedo(*m, {0.f, kPi / 2, kPi, 2.5f}, {450.f, 650.f});
        if (std::string(metal) == "metal=perfect" && std::string(a) == "alpha=0.05") CHECK(worst > 0.8);
      }
}

TEST_CASE("tilted_conductor: sampler matches its pdf (chi-square)") {
  struct Case {
    std::vector<std::string> kv;
    float theta_deg, phi;
  };
  // 85° at φ = π lies behind the tilted horizon (R wi has z < 0): the D·cos branch.
  std::vector<Case> cases = {{{}, 30.f, 0.f},  {{}, 60.f, kPi}, {{}, 85.f, kPi}, {{}, 85.f, 0.3f},
                             {{}, 45.f, 1.7f}, {{"alpha_x=0.4", "alpha_y=0.2", "tilt_deg=35"}, 70.f, 2.8f},
                             {{"alpha_x=0.4", "alpha_y=0.2", "tilt_deg=35"}, 10.f, 0.f}};
  for (const auto& c : cases) {
    auto m = model("tilted_conductor", c.kv);
    test::Chi2Options opt;
    opt.samples = 400000;
    opt.cos_bins = 40;
    opt.phi_bins = 80;
    opt.integration_res = 24;
    opt.num_tests = int(cases.size());
    auto r = test::chi2_test_brdf(*m, deg_dir(c.theta_deg, c.phi), opt);
    INFO(m->describe() << " theta_i " << c.theta_deg << " phi " << c.phi << ": " << r.message);
    CHECK(r.passed);
    CHECK(r.pdf_integral == Approx(r.valid_fraction).margin(5e-3));
    // From the riser side near grazing most sampled facets face away from wi or reflect below
    // the horizon (8 % of the samples survive at 85°, φ = π; 12 % at 70°, 2.8, tilt 35°): the
    // light there mostly meets the risers. Facing the facets, nearly all samples are valid.
    CHECK(r.valid_fraction > (std::cos(c.phi) > 0 ? 0.8 : 0.05));
  }
}

TEST_CASE("tilted_conductor: parameter errors name the parameter") {
  CHECK_THROWS_WITH(model("tilted_conductor", {"tilt_deg=60"}), Catch::Contains("tilt_deg"));
  CHECK_THROWS_WITH(model("tilted_conductor", {"alpha=0"}), Catch::Contains("alpha"));
  CHECK_THROWS_WITH(model("tilted_conductor", {"metal=tin"}), Catch::Contains("tin"));
  CHECK_THROWS_WITH(model("tilted_conductor", {"metal=gold", "k=2"}), Catch::Contains("either"));
}

// ---------------------------------------------------------------------------------------------
// virtual acquisition

namespace {
AcquisitionSettings small(int reduction = 1) {
  AcquisitionSettings s = acquisition_preset("small", false, false);
  s.reduction = reduction;
  s.progress = false;
  s.description = "test";
  return s;
}
const std::vector<float> kHero{455.f, 530.f, 605.f, 680.f};
}  // namespace

TEST_CASE("stand-ins: measured at the small preset and read back", "[rgl]") {
  std::string dir = test::scratch_dir("standins_acq");
  SECTION("tilted_conductor -> .bsdf, reduction 1, the asymmetry kept") {
    auto m = model("tilted_conductor");
    RglTables t = acquire_rgl(*m, small());
    std::string path = dir + "/tilted.bsdf";
    write_rgl_file(path, t);
    RglBrdf b(read_rgl_tables(TensorFile(path), {}), path);
    CHECK_FALSE(b.isotropic());
    CHECK(b.reduction() == 1);
    CHECK(t.phi_i.front() == Approx(-kPi));
    CHECK(t.phi_i.back() == Approx(kPi));
    Vec3 wi = deg_dir(30.f, 0.f), wi2 = deg_dir(30.f, kPi), wo{0, 0, 1};
    double rf = eval_at(b, wi, wo, 550.f) / eval_at(b, wi2, wo, 550.f);
    double rm = eval_at(*m, wi, wo, 550.f) / eval_at(*m, wi2, wo, 550.f);
    auto e = test::relative_error(b, *m, 20000, kHero, 5, std::cos(80.f * kPiD / 180));
    INFO("asymmetry: file " << rf << ", model " << rm << "; error vs model: median " << e.median << " p99 "
                            << e.p99);
    CHECK(rf > 10);
    CHECK(rf == Approx(rm).epsilon(0.2));
    // Interpolation error of the small preset's 16² data grids (θ ≤ 80°): measured 7.8 %
    // median; the untilted model (tilt_deg=0, the plain GGX conductor) reads 4.2 %.
    CHECK(e.median < 0.12);
    // A reduction would fold φi onto half (or a quarter) of the circle: refused.
    for (int r : {2, 4})
      CHECK_THROWS_WITH(acquire_rgl(*m, small(r)), Catch::Contains(str("reduction ", r)) &&
                                                       Catch::Contains("reduction 1"));
  }
  SECTION("glossy -> .bsdf and MERL .binary") {
    auto m = model("glossy");
    RglTables t = acquire_rgl(*m, small());
    std::string path = dir + "/glossy.bsdf";
    write_rgl_file(path, t);
    RglBrdf b(read_rgl_tables(TensorFile(path), {}), path);
    auto e = test::relative_error(b, *m, 20000, kHero, 6, std::cos(80.f * kPiD / 180));
    INFO("glossy .bsdf error vs model: median " << e.median << " p99 " << e.p99);
    // measured 5.8 % median: the base is captured (no ndf(): the NDF comes from retro-reflection,
    // whose diffuse floor spreads the data grid over the hemisphere); the p99 is the peak
    CHECK(e.median < 0.1);
    // glossy is isotropic: a reduction is accepted
    CHECK_NOTHROW(acquire_rgl(*m, small(4)));

    std::string merl = dir + "/glossy.binary";
    write_merl_from_model(*m, merl);
    auto mb = MerlBrdf::load(merl);
    CHECK(mb->no_data_count() < MerlBrdf::kCells / 2);  // the cells below the horizon only
    // At the cell centres the file holds fr at the nominal channel wavelengths.
    std::mt19937 rng(2);
    std::uniform_int_distribution<size_t> cell(0, MerlBrdf::kCells - 1);
    int checked = 0;
    for (int i = 0; i < 2000; ++i) {
      size_t c = cell(rng);
      double th, td, pd;
      MerlBrdf::cell_center(c, th, td, pd);
      Vec3 wi, wo;
      half_diff_to_dirs({float(th), 0.f, float(td), float(pd)}, wi, wo);
      if (!(wi.z > 1e-3f && wo.z > 1e-3f) || MerlBrdf::cell_index(wi, wo) != long(c)) continue;
      float got[3], want[3];
      mb->eval_bands(wi, wo, got);
      m->eval(wi, wo, std::span<const float>(kRgbNominal, 3), want);
      for (int k = 0; k < 3; ++k) CHECK(got[k] == Approx(want[k]).epsilon(1e-5));
      ++checked;
    }
    CHECK(checked > 500);
  }
}
