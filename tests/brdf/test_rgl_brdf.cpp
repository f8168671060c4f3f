// RGL measured BSDF reader: evaluation against an independent double-precision reference of
// the reference loader's algorithm (powitacq; REFERENCES.md §1), written here from the math —
// conditional CDFs of a bilinear density, linear interpolation over (φi, θi, λ) with the weight
// clamped at the ends — for spectral and RGB, isotropic (1 or 2 φi) and anisotropic files
// (reductions 1, 2, 4); sample() against pdf(); band-range loading; degenerate inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "rgl_test_models.h"
#include "rgl_test_tables.h"
#include "support/chi2.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

constexpr double kPiRef = 3.14159265358979323846;

/// A conditioned bilinear table or distribution on [0,1]², in double.
struct RefWarp {
  int w = 0, h = 0;
  std::vector<std::vector<double>> params;
  std::vector<double> data;  // normalised per slice (∫ over [0,1]² = 1) if a distribution

  RefWarp(int w_, int h_, const std::vector<float>& d, std::vector<std::vector<float>> p, bool dist)
      : w(w_), h(h_), data(d.begin(), d.end()) {
    for (auto& v : p) params.emplace_back(v.begin(), v.end());
    if (!dist) return;
    for (size_t s = 0; s < data.size() / (w * h); ++s) {
      double integral = 0;  // exact integral of the bilinear interpolant
      for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x + 1 < w; ++x)
          integral += 0.25 * (at(s, x, y) + at(s, x + 1, y) + at(s, x, y + 1) + at(s, x + 1, y + 1));
      integral /= double(w - 1) * (h - 1);
      for (int i = 0; i < w * h; ++i) data[s * w * h + i] /= integral;
    }
  }
  double at(size_t s, int x, int y) const { return data[s * w * h + size_t(y) * w + x]; }

  /// (slice, weight) pairs of the linear interpolation over the parameters.
  std::vector<std::pair<size_t, double>> corners(const std::vector<double>& p) const {
    std::vector<std::pair<size_t, double>> c{{0, 1.0}};
    size_t stride = 1;
    for (int d = int(params.size()) - 1; d >= 0; --d) {
      const auto& v = params[d];
      int n = int(v.size());
      std::vector<std::pair<size_t, double>> next;
      if (n == 1) {
        stride *= n;
        continue;
      }
      int i = 0;  // the last grid value ≤ p (clamped to the first interval)
      while (i + 2 < n && v[i + 1] <= p[d]) ++i;
      double t = std::clamp((p[d] - v[i]) / (v[i + 1] - v[i]), 0.0, 1.0);
      for (auto [s, wt] : c) {
        next.push_back({s + i * stride, wt * (1 - t)});
        next.push_back({s + (i + 1) * stride, wt * t});
      }
      c = next;
      stride *= n;
    }
    return c;
  }
  double node(const std::vector<std::pair<size_t, double>>& c, int x, int y) const {
    double v = 0;
    for (auto [s, wt] : c) v += wt * at(s, x, y);
    return v;
  }
  double eval(double ux, double uy, const std::vector<std::pair<size_t, double>>& c) const {
    double px = ux * (w - 1), py = uy * (h - 1);
    int ix = std::clamp(int(std::floor(px)), 0, w - 2), iy = std::clamp(int(std::floor(py)), 0, h - 2);
    double fx = px - ix, fy = py - iy;
    return (1 - fy) * ((1 - fx) * node(c, ix, iy) + fx * node(c, ix + 1, iy)) +
           fy * ((1 - fx) * node(c, ix, iy + 1) + fx * node(c, ix + 1, iy + 1));
  }
  /// Cumulative integral along row y from 0 to node x (unit-square measure).
  double row_cdf(const std::vector<std::pair<size_t, double>>& c, int y, int x) const {
    double s = 0;
    for (int k = 0; k < x; ++k) s += 0.5 * (node(c, k, y) + node(c, k + 1, y)) / (w - 1);
    return s;
  }
  /// The marginal-conditional CDF (F_x(x | y), F_y(y)) of the bilinear density at u.
  std::pair<double, double> invert(double ux, double uy,
                                   const std::vector<std::pair<size_t, double>>& c) const {
    double px = ux * (w - 1), py = uy * (h - 1);
    int ix = std::clamp(int(std::floor(px)), 0, w - 2), iy = std::clamp(int(std::floor(py)), 0, h - 2);
    double fx = px - ix, fy = py - iy;
    double r0 = row_cdf(c, iy, w - 1), r1 = row_cdf(c, iy + 1, w - 1);
    double marg = 0;
    for (int k = 0; k < iy; ++k) marg += 0.5 * (row_cdf(c, k, w - 1) + row_cdf(c, k + 1, w - 1)) / (h - 1);
    double c0 = (1 - fy) * node(c, ix, iy) + fy * node(c, ix, iy + 1);
    double c1 = (1 - fy) * node(c, ix + 1, iy) + fy * node(c, ix + 1, iy + 1);
    double fxm = (1 - fy) * row_cdf(c, iy, ix) + fy * row_cdf(c, iy + 1, ix) +
                 fx * (c0 + 0.5 * fx * (c1 - c0)) / (w - 1);
    double fym = marg + fy * (r0 + 0.5 * fy * (r1 - r0)) / (h - 1);
    return {fxm / ((1 - fy) * r0 + fy * r1), fym};
  }
};

/// The reference loader's eval (fr·cos θo) and pdf, in double, with Mitsuba's reductions.
struct RefRgl {
  RglTables t;
  RefWarp ndf, sigma, vndf, lum, values;
  explicit RefRgl(const RglTables& tt)
      : t(tt), ndf(t.ndf_w, t.ndf_h, t.ndf, {}, false), sigma(t.sigma_w, t.sigma_h, t.sigma, {}, false),
        vndf(t.vndf_w, t.vndf_h, t.vndf, {t.phi_i, t.theta_i}, true),
        lum(t.n, t.n, t.luminance, {t.phi_i, t.theta_i}, true),
        values(t.n, t.n, t.values,
               {t.phi_i, t.theta_i, t.rgb ? std::vector<float>{0, 1, 2} : t.wavelengths}, false) {}

  struct Dirs {
    double wi[3], wo[3];
  };
  Dirs mirrored(const Vec3& a, const Vec3& b) const {
    Dirs d{{a.x, a.y, a.z}, {b.x, b.y, b.z}};
    int r = t.reduction();
    bool flip_x = r == 4 ? a.x >= 0 : (r == 2 && a.y >= 0), flip_y = r >= 2 && a.y >= 0;
    if (flip_x) d.wi[0] = -d.wi[0], d.wo[0] = -d.wo[0];  // reduction 2: a rotation by π
    if (flip_y) d.wi[1] = -d.wi[1], d.wo[1] = -d.wo[1];  // reduction 4: two mirrors
    return d;
  }
  struct Query {
    double phi_i, theta_i, u_wi[2], u_wm[2], theta_m;
    double wi_dot_wm;
  };
  Query query(const Dirs& d) const {
    double m[3] = {d.wi[0] + d.wo[0], d.wi[1] + d.wo[1], d.wi[2] + d.wo[2]};
    double l = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    for (double& x : m) x /= l;
    double li = std::sqrt(d.wi[0] * d.wi[0] + d.wi[1] * d.wi[1] + d.wi[2] * d.wi[2]);
    Query q;
    q.theta_i = std::acos(d.wi[2] / li);
    q.phi_i = std::atan2(d.wi[1], d.wi[0]);
    q.theta_m = std::acos(std::min(1.0, m[2]));
    double phi_m = std::atan2(m[1], m[0]);
    q.u_wi[0] = std::sqrt(q.theta_i * 2 / kPiRef);
    q.u_wi[1] = (q.phi_i + kPiRef) / (2 * kPiRef);
    q.u_wm[0] = std::sqrt(q.theta_m * 2 / kPiRef);
    q.u_wm[1] = (t.isotropic() ? phi_m - q.phi_i : phi_m) / (2 * kPiRef) + 0.5;
    q.u_wm[1] -= std::floor(q.u_wm[1]);
    q.wi_dot_wm = d.wi[0] * m[0] + d.wi[1] * m[1] + d.wi[2] * m[2];
    return q;
  }
  /// fr·cos θo at channel/band parameter value `param` (λ in nm, or channel 0..2).
  double fr_cos(const Vec3& wi, const Vec3& wo, double param) const {
    if (!(wi.z > 0 && wo.z > 0)) return 0;
    Query q = query(mirrored(wi, wo));
    auto c2 = vndf.corners({q.phi_i, q.theta_i});
    auto [sx, sy] = vndf.invert(q.u_wm[0], q.u_wm[1], c2);
    double v = values.eval(sx, sy, values.corners({q.phi_i, q.theta_i, param}));
    if (t.rgb) v = std::max(0.0, v);
    return v * ndf.eval(q.u_wm[0], q.u_wm[1], {{0, 1.0}}) /
           (4 * sigma.eval(q.u_wi[0], q.u_wi[1], {{0, 1.0}}));
  }
  /// ndf(u_wm) / (4 σ(u_wi)): the scale of fr·cos θo (the value tables hold O(1) numbers).
  double factor(const Vec3& wi, const Vec3& wo) const {
    if (!(wi.z > 0 && wo.z > 0)) return 0;
    Query q = query(mirrored(wi, wo));
    return ndf.eval(q.u_wm[0], q.u_wm[1], {{0, 1.0}}) /
           (4 * sigma.eval(q.u_wi[0], q.u_wi[1], {{0, 1.0}}));
  }
  double pdf(const Vec3& wi, const Vec3& wo) const {
    if (!(wi.z > 0 && wo.z > 0)) return 0;
    Query q = query(mirrored(wi, wo));
    auto c2 = vndf.corners({q.phi_i, q.theta_i});
    auto [sx, sy] = vndf.invert(q.u_wm[0], q.u_wm[1], c2);
    double p = vndf.eval(q.u_wm[0], q.u_wm[1], c2) * lum.eval(sx, sy, c2);
    double jac = std::max(2 * kPiRef * kPiRef * q.u_wm[0] * std::sin(q.theta_m), 1e-6) * 4 * q.wi_dot_wm;
    return p / jac;
  }
};

Vec3 random_dir(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  return sample_uniform_hemisphere({u(rng), u(rng)});
}

struct Config {
  const char* name;
  test::RandomTablesSpec spec;
};
std::vector<Config> configs() {
  std::vector<Config> c;
  for (bool rgb : {false, true}) {
    test::RandomTablesSpec s;
    s.rgb = rgb;
    s.n_phi = 1;
    c.push_back({rgb ? "RGB isotropic (1 phi_i)" : "spectral isotropic (1 phi_i)", s});
    s.n_phi = 2;
    c.push_back({rgb ? "RGB isotropic (2 phi_i)" : "spectral isotropic (2 phi_i)", s});
    for (int r : {1, 2, 4}) {
      s.n_phi = 5;
      s.reduction = r;
      c.push_back({rgb ? (r == 1 ? "RGB aniso r1" : r == 2 ? "RGB aniso r2" : "RGB aniso r4")
                       : (r == 1 ? "spectral aniso r1" : r == 2 ? "spectral aniso r2" : "spectral aniso r4"),
                   s});
    }
  }
  return c;
}

}  // namespace

TEST_CASE("Warp2D: invert undoes sample, and the density matches eval", "[rgl]") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> data;
  std::vector<float> p0{-1.f, 0.f, 2.f}, p1{0.5f, 1.5f};
  for (int i = 0; i < 3 * 2 * 6 * 4; ++i) data.push_back(0.02f + u(rng));
  Warp2D<2> w(6, 4, data, {p0, p1}, Warp2D<2>::Kind::Distribution);
  for (int i = 0; i < 2000; ++i) {
    float param[2] = {-1.5f + 4.f * u(rng), 0.f + 2.f * u(rng)};  // also beyond the ends
    Vec2 s{u(rng), u(rng)};
    auto [pos, pdf] = w.sample(s, param);
    auto [back, pdf2] = w.invert(pos, param);
    // float round trip through two quadratic solves and CDF sums: a few 1e-5 of the square
    REQUIRE(std::abs(back.x - s.x) < 1e-4f);
    REQUIRE(std::abs(back.y - s.y) < 1e-4f);
    REQUIRE(pdf == Approx(pdf2).epsilon(1e-4));
    REQUIRE(w.eval(pos, param) == Approx(pdf).epsilon(1e-4));
  }
  // A zero slice is sampled uniformly (powitacq would return NaN) and stays finite.
  std::vector<float> zero(2 * 2, 0.f);
  Warp2D<0> z(2, 2, zero, {}, Warp2D<0>::Kind::Distribution);
  auto [pos, pdf] = z.sample({0.3f, 0.7f}, nullptr);
  CHECK(pos.x == Approx(0.3f));
  CHECK(pdf == Approx(1.f));
}

TEST_CASE("RGL eval and pdf equal the reference algorithm, ends of every table included", "[rgl]") {
  std::string dir = test::scratch_dir("rgl_reference");
  const std::vector<float> lambdas{380.f, 400.f, 455.5f, 550.f, 612.f, 700.f, 750.f};
  for (const auto& cfg : configs()) {
    SECTION(cfg.name) {
      RglTables t = test::random_rgl_tables(cfg.spec, 11);
      std::string path = dir + "/t.bsdf";
      write_rgl_file(path, t);
      BrdfPtr b = load_rgl(path, {});
      const auto& rgl = static_cast<const RglBrdf&>(*b);
      RefRgl ref(t);
      CHECK(rgl.isotropic() == (cfg.spec.n_phi <= 2));
      CHECK(rgl.reduction() == (cfg.spec.n_phi <= 2 ? 1 : cfg.spec.reduction));
      CHECK(b->band_kind() == (cfg.spec.rgb ? BandKind::Rgb : BandKind::Spectral));
      std::mt19937_64 rng(3);
      const size_t nb = t.n_bands();
      std::vector<float> cosb(nb), frb(nb), frl(lambdas.size());
      for (int i = 0; i < 1500; ++i) {
        Vec3 wi = random_dir(rng), wo = random_dir(rng);
        if (i % 10 == 0) wi = normalize(Vec3{wi.x, wi.y, 0.02f});  // grazing, beyond θi's end
        if (i % 10 == 1) wi = normalize(Vec3{0.01f * wi.x, 0.01f * wi.y, 1.f});  // before θi's start
        rgl.eval_cos_bands(wi, wo, cosb);
        b->eval_bands(wi, wo, frb);
        b->eval(wi, wo, lambdas, frl);
        double scale = ref.factor(wi, wo);
        for (size_t k = 0; k < nb; ++k) {
          double r = ref.fr_cos(wi, wo, t.rgb ? double(k) : double(t.wavelengths[k]));
          // float vs double through the same algorithm: ~1e-6 relative per step, and the
          // inverted position's float error times the data gradient (values O(1) per cell)
          REQUIRE(std::abs(cosb[k] - r) <= 1e-4 * (std::abs(r) + scale));
          REQUIRE(std::abs(frb[k] * wo.z - r) <= 1e-4 * (std::abs(r) + scale));
        }
        for (size_t k = 0; k < lambdas.size(); ++k) {
          double r;
          if (t.rgb) {
            float basis[3];
            rgb_basis(lambdas[k], basis);
            r = 0;
            for (int c = 0; c < 3; ++c) r += basis[c] * ref.fr_cos(wi, wo, c);
          } else {
            r = ref.fr_cos(wi, wo, lambdas[k]);  // 380 and 750 nm: clamped to the end bands
          }
          REQUIRE(std::abs(frl[k] * wo.z - r) <= 1e-4 * (std::abs(r) + scale));
        }
        double rp = ref.pdf(wi, wo);
        REQUIRE(std::abs(b->pdf(wi, wo) - rp) <= 1e-4 * (rp + 1e-3));
      }
    }
  }
}

TEST_CASE("RGL sample() draws from pdf(): chi-square and per-sample agreement", "[rgl]") {
  for (const auto& cfg : configs()) {
    if (cfg.spec.rgb) continue;  // sampling does not depend on the value tables
    SECTION(cfg.name) {
      RglBrdf b(test::random_rgl_tables(cfg.spec, 21), "random");
      std::mt19937_64 rng(9);
      std::uniform_real_distribution<float> u(0.f, 1.f);
      for (int i = 0; i < 2000; ++i) {
        Vec3 wi = random_dir(rng);
        BrdfSample s = b.sample(wi, {u(rng), u(rng)});
        if (s.pdf == 0) continue;
        REQUIRE(s.wo.z > 0);
        REQUIRE(std::abs(length(s.wo) - 1) < 1e-4f);
        // the same density computed backwards through invert(); float noise of the warps.
        // Near the pole of the half vector the square map's Jacobian ∝ u³ turns the ~1e-7
        // error of θm recomputed from (wi, wo) into a large relative error: skip θm < 0.01.
        if (theta_of(normalize(wi + s.wo)) < 0.01f) continue;
        REQUIRE(b.pdf(wi, s.wo) == Approx(s.pdf).epsilon(2e-3));
      }
      test::Chi2Options opt;
      opt.samples = 300000;
      opt.num_tests = 5;
      opt.integration_res = 24;  // the pdf has kinks (bilinear tables): integrate cells finely
      for (Vec3 wi : {normalize(Vec3{-0.5f, 0.4f, 0.6f})}) {
        auto r = test::chi2_test([&](Vec2 uu) { return b.sample(wi, uu); },
                                 [&](const Vec3& w) { return test::pdf_above_horizon(b, wi, w); }, opt);
        INFO(r.message);
        CHECK(r.passed);
        // sample() fails only when wo lands below the horizon; pdf() integrates to the rest
        CHECK(r.pdf_integral == Approx(r.valid_fraction).epsilon(0.01));
      }
    }
  }
}

TEST_CASE("RGL band-range loading holds only the needed bands, with identical values", "[rgl]") {
  std::string dir = test::scratch_dir("rgl_bands");
  test::RandomTablesSpec spec;
  spec.wavelengths.clear();
  for (int i = 0; i < 20; ++i) spec.wavelengths.push_back(400.f + 15.f * i);  // 400..685
  RglTables t = test::random_rgl_tables(spec, 4);
  std::string path = dir + "/bands.bsdf";
  write_rgl_file(path, t);
  BrdfPtr full = load_rgl(path, {});
  LoadOptions opt;
  opt.lambda_min = 452.f;  // bands 460..535 inside, 445 and 550 the neighbours
  opt.lambda_max = 540.f;
  BrdfPtr part = load_rgl(path, opt);
  std::vector<float> expect{445, 460, 475, 490, 505, 520, 535, 550};
  CHECK(std::vector<float>(part->bands().begin(), part->bands().end()) == expect);
  const auto& pr = static_cast<const RglBrdf&>(*part);
  const auto& fr = static_cast<const RglBrdf&>(*full);
  // memory: the value tables shrink in proportion to the bands held
  size_t band_bytes = (t.n_phi() * t.n_theta() * t.n * t.n + 1) * sizeof(float);  // + its λ
  CHECK(fr.memory_bytes() - pr.memory_bytes() == (20 - expect.size()) * band_bytes);
  std::mt19937_64 rng(1);
  std::vector<float> lambdas{452.f, 460.f, 497.3f, 540.f}, a(4), b(4);
  for (int i = 0; i < 500; ++i) {
    Vec3 wi = random_dir(rng), wo = random_dir(rng);
    full->eval(wi, wo, lambdas, a);
    part->eval(wi, wo, lambdas, b);
    REQUIRE(a == b);  // the same bands with the same weights: bit-identical
  }
  // ranges at or beyond the ends of the bands
  CHECK(rgl_band_range(spec.wavelengths, 0.f, 1e30f) == std::pair<uint32_t, uint32_t>{0, 19});
  CHECK(rgl_band_range(spec.wavelengths, 100.f, 200.f) == std::pair<uint32_t, uint32_t>{0, 0});
  CHECK(rgl_band_range(spec.wavelengths, 900.f, 950.f) == std::pair<uint32_t, uint32_t>{19, 19});
  CHECK(rgl_band_range(spec.wavelengths, 401.f, 402.f) == std::pair<uint32_t, uint32_t>{0, 1});
  CHECK(rgl_band_range(spec.wavelengths, 415.f, 415.f) == std::pair<uint32_t, uint32_t>{0, 2});
  opt.lambda_min = 600.f;
  opt.lambda_max = 500.f;
  CHECK_THROWS_WITH(load_rgl(path, opt), Catch::Contains("is empty"));
}

TEST_CASE("RGL eval: below the horizon, NaN and grazing directions", "[rgl]") {
  RglBrdf b(test::random_rgl_tables({}, 2), "random");
  std::vector<float> out(5, -1.f), lam{500.f};
  Vec3 up = normalize(Vec3{0.2f, 0.1f, 0.9f});
  b.eval_bands(up, Vec3{0.f, 0.6f, -0.8f}, out);
  CHECK(out == std::vector<float>(5, 0.f));
  b.eval_bands(Vec3{0.f, 0.f, -1.f}, up, out);
  CHECK(out == std::vector<float>(5, 0.f));
  float nan = std::nanf("");
  b.eval_bands(Vec3{nan, 0.f, 1.f}, up, out);
  for (float v : out) CHECK(std::isfinite(v));
  CHECK(b.pdf(up, Vec3{0, 0, -1}) == 0.f);
  CHECK(b.sample(Vec3{0, 0, -1}, {0.5f, 0.5f}).pdf == 0.f);
  // grazing but above the horizon: finite (cos θo floored at 1e-6 when dividing)
  Vec3 graze = normalize(Vec3{1.f, 0.f, 1e-7f});
  b.eval_bands(up, graze, out);
  for (float v : out) CHECK(std::isfinite(v));
  b.eval_bands(graze, graze, out);
  for (float v : out) CHECK(std::isfinite(v));
  CHECK(std::isfinite(b.pdf(graze, up)));
}
