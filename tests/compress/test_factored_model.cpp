// The factored model as a BRDF (compress/factored_model.h): exact table values at grid nodes,
// reciprocity, band interpolation, zero below the horizon, and the sampler against its pdf
// (chi-square, tests/support/chi2.h).
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/angles.h"
#include "compress/factored_model.h"
#include "compress/presets.h"
#include "support/chi2.h"

using namespace facet;
using namespace facet::compress;

namespace {
// A model with a narrow anisotropic lobe in D (width w in θh, φh-dependent).
FactoredModel lobe_model(double width, double rho_d, bool sqrt_th = true) {
  FactoredModel m;
  m.grid = make_grid(32, 16, 16, 8, 16, sqrt_th);
  m.wavelengths = {450.f, 650.f};
  for (int b = 0; b < 2; ++b) {
    BandTables t;
    t.rho_d = float(rho_d * (1 + b));
    t.rho_s = 0.5f;
    for (int i = 0; i < m.grid.theta_h.n; ++i)
      for (int j = 0; j < m.grid.phi_h.n; ++j) {
        double th = m.grid.theta_h.node(i), ph = m.grid.phi_h.node(j);
        double wph = width * (1 + 0.8 * std::cos(2 * ph));
        t.D.push_back(float(std::exp(-th * th / (wph * wph)) / (wph * wph)));
      }
    for (int i = 0; i < m.grid.theta_d.n; ++i) t.F.push_back(1.f + 0.1f * i);
    for (int i = 0; i < m.grid.g.n; ++i) t.G.push_back(i + 1 == m.grid.g.n ? 0.f : float(std::cos(m.grid.g.node(i))));
    m.bands.push_back(t);
  }
  return m;
}
}  // namespace

TEST_CASE("factored model takes its table values at grid nodes") {
  FactoredModel m = lobe_model(0.2, 0.05);
  FactoredBrdf f(m);
  const GridSpec& g = m.grid;
  int checked = 0;
  for (int i = 2; i < g.theta_h.n; i += 7)
    for (int j = 0; j < g.phi_h.n; j += 5)
      for (int k = 1; k < g.theta_d.n / 2; k += 3) {
        HalfDiff a{float(g.theta_h.node(i)), float(g.phi_h.node(j)), float(g.theta_d.node(k)), 0.7f};
        Vec3 wi, wo;
        half_diff_to_dirs(a, wi, wo);
        if (wi.z < 0.05f || wo.z < 0.05f) continue;
        Lerp gi = g.g.lerp(theta_of(wi)), go = g.g.lerp(theta_of(wo));
        const BandTables& t = m.bands[0];
        double G = ((1 - gi.t) * t.G[gi.i0] + gi.t * t.G[gi.i1]) * ((1 - go.t) * t.G[go.i0] + go.t * t.G[go.i1]);
        double expect = t.rho_d + t.rho_s * t.D[size_t(i) * g.phi_h.n + j] * t.F[k] * G / (wi.z * wo.z);
        float v[2];
        f.eval_bands(wi, wo, v);
        // Node lookups from recomputed angles are off by float rounding (~1e-6 in the node
        // coordinate) times the neighbour difference: 1e-4 relative is ample.
        CHECK(v[0] == Approx(expect).epsilon(1e-4));
        ++checked;
      }
  CHECK(checked > 10);
}

TEST_CASE("factored model is reciprocal, zero below the horizon, interpolates bands") {
  FactoredBrdf f(lobe_model(0.3, 0.05));
  Vec3 wi = normalize(Vec3{0.3f, -0.2f, 0.8f}), wo = normalize(Vec3{-0.4f, 0.5f, 0.6f});
  float a[2], b[2];
  f.eval_bands(wi, wo, a);
  f.eval_bands(wo, wi, b);
  CHECK(a[0] == Approx(b[0]).epsilon(1e-5));
  CHECK(a[1] == Approx(b[1]).epsilon(1e-5));
  CHECK(eval_at(f, wi, Vec3{0.f, 0.6f, -0.8f}, 450.f) == 0.f);
  CHECK(eval_at(f, wi, wo, 550.f) == Approx(0.5f * (a[0] + a[1])).epsilon(1e-6));
  CHECK(eval_at(f, wi, wo, 300.f) == Approx(a[0]));  // clamped outside the bands
  CHECK(eval_at(f, wi, wo, 900.f) == Approx(a[1]));
  // Grazing: finite.
  Vec3 graz = normalize(Vec3{1.f, 0.f, 1e-7f});
  CHECK(std::isfinite(eval_at(f, graz, wo, 450.f)));
  CHECK(std::isfinite(eval_at(f, graz, normalize(Vec3{-1.f, 0.f, 1e-7f}), 450.f)));
}

TEST_CASE("factored model sampler matches its pdf (chi-square)") {
  // Five configurations: broad and narrow lobes, uniform and square-root grids, several wi;
  // they share the significance level (Šidák).
  struct Case { double width, rho_d; bool sqrt_th; Vec3 wi; };
  std::vector<Case> cases = {{0.3, 0.05, true, normalize(Vec3{0.2f, 0.1f, 0.95f})},
                             {0.05, 0.0, true, normalize(Vec3{0.5f, 0.3f, 0.6f})},
                             {0.05, 0.02, false, normalize(Vec3{-0.3f, 0.4f, 0.5f})},
                             {0.6, 0.5, true, normalize(Vec3{0.9f, 0.f, 0.2f})},
                             {0.1, 0.0, true, normalize(Vec3{0.1f, -0.2f, 0.97f})}};
  for (const auto& c : cases) {
    FactoredBrdf f(lobe_model(c.width, c.rho_d, c.sqrt_th));
    test::Chi2Options o;
    o.num_tests = int(cases.size());
    o.samples = 400000;
    // The sampled density is piecewise constant over (θh, φh) cells, so the pdf of wo jumps
    // across the cell images; Simpson's rule converges only as O(1/res) across a jump, so the
    // per-bin integral needs a fine sub-grid (60², error ≲ 0.3 % of a bin) to stay below the
    // statistical noise of ~1000 expected samples per bin.
    o.integration_res = 60;
    auto r = test::chi2_test_brdf(f, c.wi, o);
    INFO("width " << c.width << " rho_d " << c.rho_d << ": " << r.message);
    CHECK(r.passed);
    // Samples that fail (wo below the horizon) are missing from the density's integral.
    CHECK(r.pdf_integral == Approx(r.valid_fraction).epsilon(0.02));
  }
}

TEST_CASE("narrow lobe: sampled elevation histogram matches the pdf near the pole") {
  // A lobe 0.02 rad wide at normal incidence is narrower than the chi-square test's bins, so
  // check the θo marginal on fine bins (0.005 rad) instead: counts against the pdf integrated
  // with a fine midpoint rule, each within 5 standard deviations of its Poisson noise.
  FactoredBrdf f(lobe_model(0.02, 0.0));
  Vec3 wi{0, 0, 1};
  const int nb = 24, n = 400000;
  const double dth = 0.005;
  std::vector<double> hist(nb, 0.0), expect(nb, 0.0);
  uint64_t state = 12345;
  auto rnd = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return std::min(float((state >> 40) * 0x1p-24), 0.99999994f);
  };
  for (int k = 0; k < n; ++k) {
    BrdfSample s = f.sample(wi, {rnd(), rnd()});
    if (!(s.pdf > 0)) continue;
    int b = int(theta_of(s.wo) / dth);
    if (b < nb) hist[b] += 1;
  }
  for (int b = 0; b < nb; ++b)
    for (int a = 0; a < 40; ++a) {
      double th = (b + (a + 0.5) / 40) * dth;
      for (int p = 0; p < 64; ++p) {
        double ph = (p + 0.5) * 2 * kPiD / 64;
        expect[b] += f.pdf(wi, spherical_direction(float(th), float(ph))) * std::sin(th) * (dth / 40) * (2 * kPiD / 64) * n;
      }
    }
  double total = 0;
  for (int b = 0; b < nb; ++b) {
    INFO("bin " << b << ": " << hist[b] << " samples, expected " << expect[b]);
    CHECK(std::abs(hist[b] - expect[b]) < 5 * std::sqrt(expect[b] + 1) + 1e-3 * expect[b]);
    total += hist[b];
  }
  CHECK(total > 0.5 * n);  // the lobe holds most of the samples
}

TEST_CASE("d_cos_integral: right for every phi_h period the grid accepts, against a numerical integral") {
  // D(θh, φh) = g(φh), a φh profile with 6 nodes per period and no θh dependence, so that the
  // midpoint rule along θh is exact (∫ cos θ sin θ over the θh cells sums to 1/2) and only the
  // φh treatment is tested. Reference: ∫ over the whole circle of eval_d (the evaluator's own
  // interpolation, wrapped with the grid's period) by the midpoint rule with 2^17 points. eval_d
  // is piecewise linear in φ with 6·2π/P kinks, where the midpoint rule errs by at most
  // h²/8·|slope jump| ≈ 1e-10 each, and float rounding of eval_d is ~1e-7 relative: 1e-5.
  // With the old factor 2P/π the period π/2 read 1/4 of the integral, π/3 1/9.
  for (int k : {1, 2, 3, 4}) {
    GridSpec g = make_grid(8, 6, 4, 4, 4, true);
    g.phi_h.hi = float(kPiD / k);
    validate_grid(g, "test");
    std::vector<double> D;
    for (int i = 0; i < g.theta_h.n; ++i)
      for (int j = 0; j < g.phi_h.n; ++j) D.push_back(1.0 + 0.8 * std::cos(2 * kPiD * j / g.phi_h.n) + 0.1 * j);
    std::vector<float> Df(D.begin(), D.end());
    const int m = 1 << 17;
    double ref = 0;
    for (int s = 0; s < m; ++s) {
      double phi = -kPiD + 2 * kPiD * (s + 0.5) / m;
      ref += eval_d(Df, g, 0.3f, float(phi)) * 2 * kPiD / m;
    }
    ref *= 0.5;  // ∫ cos θ sin θ dθ over [0, π/2]
    INFO("period pi/" << k << ": d_cos_integral " << d_cos_integral(D, g) << ", numerical " << ref);
    CHECK(d_cos_integral(D, g) == Approx(ref).epsilon(1e-5));
  }
  // D ≡ 1: ∫ cos θh dω = π whatever the period.
  GridSpec g = make_grid(8, 6, 4, 4, 4, true);
  g.phi_h.hi = float(kPiD / 2);
  CHECK(d_cos_integral(std::vector<double>(g.d_size(), 1.0), g) == Approx(kPiD).epsilon(1e-6));
}

TEST_CASE("grid: a phi_h period that does not divide the circle, or no period, is refused") {
  GridSpec g = make_grid(8, 6, 4, 4, 4, true);
  g.phi_h.hi = 1.f;
  CHECK_THROWS_WITH(validate_grid(g, "m.fbrdf"), Catch::Contains("m.fbrdf: grid axis phi_h has period 1") &&
                                                     Catch::Contains("does not divide 2 pi"));
  g = make_grid(8, 6, 4, 4, 4, true);
  g.phi_h.lo = 0.5f;
  g.phi_h.hi = float(0.5 + kPiD / 3);
  validate_grid(g, "m.fbrdf");  // any offset, a period of π/3
  g.phi_h.periodic = false;
  CHECK_THROWS_WITH(validate_grid(g, "m.fbrdf"), Catch::Contains("m.fbrdf: grid axis phi_h must be periodic"));
}

namespace {
// Two lobes: lobe 0 a broad lobe at the pole, lobe 1 a narrow one off the pole (θh ≈ 0.5, one
// azimuth), each with its own F; optionally F of (θd, φd).
FactoredModel two_lobe_model(bool f_phi_d) {
  FactoredModel m = lobe_model(0.4, 0.02);
  m.grid = make_grid(32, 16, 16, 8, 16, true, 1, f_phi_d);
  std::vector<BandTables> lobe = m.bands;
  for (size_t b = 0; b < m.bands.size(); ++b) {
    auto& t0 = m.bands[b];
    auto& t1 = lobe[b];
    t0.F.clear();
    t1.F.clear();
    for (int i = 0; i < m.grid.theta_d.n; ++i)
      for (int q = 0; q < m.grid.f_phi.n; ++q) {
        t0.F.push_back(1.f + 0.1f * i + 0.2f * q);
        t1.F.push_back(0.2f + 0.05f * float(i * i) + 0.1f * q);
      }
    t1.rho_d = 0;
    t1.rho_s = 20.f;
    for (int i = 0; i < m.grid.theta_h.n; ++i)
      for (int j = 0; j < m.grid.phi_h.n; ++j) {
        double th = m.grid.theta_h.node(i), ph = m.grid.phi_h.node(j);
        double d2 = (th - 0.5) * (th - 0.5) / 0.01 + (1 - std::cos(ph - 1.0)) / 0.05;
        t1.D[size_t(i) * m.grid.phi_h.n + j] = float(std::exp(-d2));
      }
  }
  m.extra_lobes.push_back(lobe);
  return m;
}
}  // namespace

TEST_CASE("several lobes: the model is their sum, reciprocal (F of θd and φd too), sampled as their sum (chi-square)") {
  for (bool f_phi_d : {false, true}) {
    FactoredModel m = two_lobe_model(f_phi_d);
    FactoredBrdf f(m);
    FactoredModel only0 = m, only1 = m;
    only0.extra_lobes.clear();
    only1.extra_lobes.clear();
    for (size_t b = 0; b < m.bands.size(); ++b) {
      only1.bands[b] = m.extra_lobes[0][b];
      only1.bands[b].fr_max = m.bands[b].fr_max;
    }
    FactoredBrdf f0(only0), f1(only1);
    for (Vec3 wi : {normalize(Vec3{0.3f, -0.2f, 0.8f}), normalize(Vec3{0.7f, 0.1f, 0.3f})})
      for (Vec3 wo : {normalize(Vec3{-0.4f, 0.5f, 0.6f}), normalize(Vec3{0.2f, 0.6f, 0.4f})}) {
        float a[2], b[2], c0[2], c1[2];
        f.eval_bands(wi, wo, a);
        f.eval_bands(wo, wi, b);
        f0.eval_bands(wi, wo, c0);
        f1.eval_bands(wi, wo, c1);
        for (int k = 0; k < 2; ++k) {
          CHECK(a[k] == Approx(c0[k] + c1[k]).epsilon(1e-6));
          CHECK(a[k] == Approx(b[k]).epsilon(1e-5));  // φd → φd + π under the swap: F's period
        }
      }
    if (f_phi_d) {
      // F(θd, φd) is read at the pair's φd: two pairs of one (θh, φh, θd) and different φd differ.
      HalfDiff p{0.3f, 0.2f, 0.6f, 0.2f}, q{0.3f, 0.2f, 0.6f, 1.4f};
      Vec3 wi1, wo1, wi2, wo2;
      half_diff_to_dirs(p, wi1, wo1);
      half_diff_to_dirs(q, wi2, wo2);
      float v1[2], v2[2], w1[2], w2[2];
      f0.eval_bands(wi1, wo1, v1);
      f0.eval_bands(wi2, wo2, v2);
      FactoredModel flat = only0;
      flat.grid.f_phi.n = 1;
      for (auto& t : flat.bands) {
        std::vector<float> col;
        for (int i = 0; i < flat.grid.theta_d.n; ++i) col.push_back(t.F[size_t(i) * m.grid.f_phi.n]);
        t.F = col;
      }
      FactoredBrdf ff(flat);
      ff.eval_bands(wi1, wo1, w1);
      ff.eval_bands(wi2, wo2, w2);
      // The φd nodes' F rise by 0.2 per node: the φd = 1.4 pair reads more than the φd = 0.2 one,
      // by more than G's change between the two pairs alone (what the one-column model shows).
      CHECK(v2[0] / v1[0] > 1.05f * (w2[0] / w1[0]));
    }
    test::Chi2Options o;
    o.num_tests = 4;
    o.samples = 400000;
    o.integration_res = 60;  // see the one-lobe sampler test
    for (Vec3 wi : {normalize(Vec3{0.2f, 0.1f, 0.95f}), normalize(Vec3{-0.5f, 0.3f, 0.6f})}) {
      auto r = test::chi2_test_brdf(f, wi, o);
      INFO("f_phi_d " << f_phi_d << ": " << r.message);
      CHECK(r.passed);
      CHECK(r.pdf_integral == Approx(r.valid_fraction).epsilon(0.02));
    }
    // The off-pole lobe is in the sampler (the chi-square test holds the sampler to its pdf,
    // not the pdf to the lobes): half vectors near (θh 0.5, φh 1.0), where lobe 1 lies, are
    // drawn several times as often as by the sampler of lobe 0 alone.
    auto near_lobe1 = [](const FactoredBrdf& brdf) {
      int near = 0, n = 20000;
      Vec3 wi = normalize(Vec3{0.f, 0.f, 1.f});
      for (int k = 0; k < n; ++k) {
        Vec2 u{(k + 0.5f) / float(n), float((k * 7919) % n) / float(n)};
        BrdfSample s = brdf.sample(wi, u);
        if (!(s.pdf > 0)) continue;
        Vec3 h = normalize(wi + s.wo);
        if (std::abs(theta_of(h) - 0.5f) < 0.15f && std::abs(std::atan2(h.y, h.x) - 1.0f) < 0.4f) ++near;
      }
      return near;
    };
    CHECK(near_lobe1(f) > 3 * near_lobe1(f0));
  }
}
