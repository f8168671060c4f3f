// Virtual acquisition (Dupuy & Jakob 2018 / Falcor's RGLAcquisition, brdf/rgl/acquisition.h):
// the written file reads back exactly; at the measured nodes the file reproduces the model to
// float precision (the reader's ndf/(4σ) undoes the acquisition's 4σ/D); between nodes the
// error shrinks as the grids are refined (interpolation is second order); the measured
// material samples consistently with its pdf (chi-square) and is reciprocal within its
// interpolation error; NDF by power iteration; θi evenly spaced in σ; RGB and reductions.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/angles.h"
#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "rgl_test_models.h"
#include "support/acquisition_nodes.h"
#include "support/chi2.h"
#include "support/test_paths.h"

using namespace facet;
using test::TestAnisoGgx;
using test::node_error;

namespace {

AcquisitionSettings small(bool rgb = false, bool iso = false, int reduction = 1) {
  AcquisitionSettings s = acquisition_preset("small", rgb, iso);
  s.reduction = reduction;
  s.progress = false;
  s.description = "test";
  return s;
}

const std::vector<float> kHero{455.f, 530.f, 605.f, 680.f};

}  // namespace

TEST_CASE("acquisition: the written file reads back exactly", "[rgl]") {
  std::string dir = test::scratch_dir("acq_roundtrip");
  TestAnisoGgx model(0.3f, 0.15f, true);
  for (bool rgb : {false, true})
    for (bool iso : {false, true}) {
      INFO((rgb ? "RGB" : "spectral") << (iso ? " isotropic" : " anisotropic"));
      RglTables t = acquire_rgl(model, small(rgb, iso));
      std::string path = dir + "/m.bsdf";
      write_rgl_file(path, t);
      TensorFile f(path);
      RglTables r = read_rgl_tables(f, {});
      CHECK(r.description == t.description);
      CHECK(r.theta_i == t.theta_i);
      CHECK(r.phi_i == t.phi_i);
      CHECK(r.ndf == t.ndf);
      CHECK(r.sigma == t.sigma);
      CHECK(r.vndf == t.vndf);
      CHECK(r.luminance == t.luminance);
      CHECK(r.values == t.values);
      CHECK(r.wavelengths == t.wavelengths);
      CHECK(r.valid == t.valid);
      CHECK(r.isotropic() == iso);
      CHECK(r.n_phi() == (iso ? 1u : 8u));
      CHECK(f.find(rgb ? "rgb" : "spectra") != nullptr);
      CHECK((f.find("valid") != nullptr) == rgb);
      std::string info = describe_rgl(path);
      CHECK_THAT(info, Catch::Contains(rgb ? "RGB" : "spectral") &&
                           Catch::Contains(iso ? "isotropic" : "anisotropic (reduction 1") &&
                           Catch::Contains(iso ? "1 phi_i x 6 theta_i" : "8 phi_i x 6 theta_i") &&
                           Catch::Contains("vndf ") && Catch::Contains("file size:") &&
                           Catch::Contains("description: test"));
      if (!rgb) CHECK_THAT(info, Catch::Contains("8 wavelengths, 400 - 700 nm"));
    }
}

TEST_CASE("acquisition: the file reproduces the model at the measured nodes", "[rgl]") {
  // At a node nothing is interpolated: data = fr·cosθo·4σ/D and eval multiplies by D/(4σ) at
  // the same points, so only float rounding remains (the VNDF warp inverts to ~1e-5 of a cell).
  const double kFloat = 2e-3;
  TestAnisoGgx aniso(0.3f, 0.15f), grey(0.4f, 0.25f, true), smooth(0.05f, 0.08f);
  SECTION("spectral anisotropic") {
    RglTables t = acquire_rgl(aniso, small());
    CHECK(node_error(RglBrdf(t, "m"), aniso, t) < kFloat);
  }
  SECTION("spectral anisotropic, near-specular") {
    RglTables t = acquire_rgl(smooth, small());
    CHECK(node_error(RglBrdf(t, "m"), smooth, t) < kFloat);
  }
  SECTION("spectral isotropic") {
    TestAnisoGgx iso(0.3f, 0.3f);
    RglTables t = acquire_rgl(iso, small(false, true));
    CHECK(node_error(RglBrdf(t, "m"), iso, t) < kFloat);
  }
  SECTION("RGB anisotropic (grey model: channels equal its value)") {
    RglTables t = acquire_rgl(grey, small(true));
    CHECK(node_error(RglBrdf(t, "m"), grey, t) < kFloat);
  }
  SECTION("RGB anisotropic, a coloured model: the channels are its colour under D65") {
    RglTables t = acquire_rgl(aniso, small(true));
    CHECK(node_error(RglBrdf(t, "m"), aniso, t) < kFloat);
  }
  SECTION("reductions 2 and 4 on a model with that symmetry") {
    for (int r : {2, 4}) {
      RglTables t = acquire_rgl(aniso, small(false, false, r));
      RglBrdf b(t, "m");
      CHECK(b.reduction() == r);
      CHECK(t.phi_i.back() == Approx(-kPi + 2 * kPi / r));
      CHECK(node_error(b, aniso, t) < kFloat);
      // the other quadrants map back onto the measured one (x and y mirrored, or rotated by π)
      CHECK(node_error(b, aniso, t, true, true) < kFloat);
      if (r == 4) {
        CHECK(node_error(b, aniso, t, true, false) < kFloat);
        CHECK(node_error(b, aniso, t, false, true) < kFloat);
      }
    }
  }
  SECTION("NDF by power iteration (model without ndf())") {
    test::TestGgxNoNdf no_ndf(0.3f, 0.3f);
    RglTables t = acquire_rgl(no_ndf, small(false, true));
    CHECK(node_error(RglBrdf(t, "m"), no_ndf, t) < kFloat);
  }
  SECTION("a registry model (Lambertian)") {
    BrdfPtr lambert = make_model("lambertian", ModelParams::parse({"albedo=0.7"}, "test"));
    RglTables t = acquire_rgl(*lambert, small(false, true));
    CHECK(node_error(RglBrdf(t, "m"), *lambert, t) < kFloat);
  }
}

TEST_CASE("acquisition: interpolation error shrinks with the grid (second order)", "[rgl]") {
  // Between nodes the file interpolates linearly in θi, φi and bilinearly in the warped data
  // square, so for a smooth lobe halving every spacing should cut the error about fourfold.
  // We require a factor of 2, leaving room for the parts that are not smooth (the horizon,
  // where data drop to zero, and the grazing incidences), and judge θ ≤ 80° only.
  TestAnisoGgx rough(0.5f, 0.35f);
  AcquisitionSettings coarse = small(), fine = small();
  fine.n_phi_i = 2 * coarse.n_phi_i - 1;
  fine.n_theta_i = 2 * coarse.n_theta_i - 1;
  fine.data_res = 2 * coarse.data_res - 1;
  fine.vndf_res = 2 * coarse.vndf_res - 1;
  fine.ndf_theta = fine.ndf_phi = 2 * coarse.ndf_theta - 1;
  const float cos80 = std::cos(80.f * kPi / 180.f);
  auto ec = test::relative_error(RglBrdf(acquire_rgl(rough, coarse), "c"), rough, 20000, kHero, 5, cos80);
  auto ef = test::relative_error(RglBrdf(acquire_rgl(rough, fine), "f"), rough, 20000, kHero, 5, cos80);
  INFO("small: median " << ec.median << " p99 " << ec.p99 << "; refined: median " << ef.median
                        << " p99 " << ef.p99);
  CHECK(ef.median < 0.5 * ec.median);
  CHECK(ef.p99 < 0.5 * ec.p99);
  // The small preset itself: a few percent (measured 1.2 % median when this was written; the
  // bound is the 1 % database target scaled by the ~4x coarser data grid).
  CHECK(ec.median < 0.04);
}

TEST_CASE("acquisition at the database preset: median error of a rough GGX within 1%", "[rgl][slow]") {
  TestAnisoGgx rough(0.5f, 0.5f);
  AcquisitionSettings db = acquisition_preset("database", false, false);
  db.progress = false;
  RglTables t = acquire_rgl(rough, db);
  CHECK(t.values.size() == size_t(16) * 8 * 195 * 32 * 32);
  auto e = test::relative_error(RglBrdf(std::move(t), "db"), rough, 100000, kHero, 7);
  INFO("median " << e.median << " p99 " << e.p99);
  CHECK(e.median < 0.01);  // the target
}

TEST_CASE("acquisition: the measured material samples by its pdf and is reciprocal", "[rgl]") {
  TestAnisoGgx aniso(0.3f, 0.15f);
  RglBrdf b(acquire_rgl(aniso, small()), "m");
  RglBrdf iso(acquire_rgl(TestAnisoGgx(0.2f, 0.2f), small(false, true)), "iso");
  test::Chi2Options opt;
  opt.samples = 400000;
  opt.num_tests = 4;
  opt.integration_res = 24;  // the pdf has kinks (bilinear tables): integrate cells finely
  for (const RglBrdf* m : {&b, &iso})
    for (Vec3 wi : {normalize(Vec3{0.2f, 0.3f, 0.9f}), normalize(Vec3{-0.7f, 0.4f, 0.35f})}) {
      auto r = test::chi2_test([&](Vec2 uu) { return m->sample(wi, uu); },
                               [&](const Vec3& w) { return test::pdf_above_horizon(*m, wi, w); }, opt);
      INFO(m->describe() << ": " << r.message);
      CHECK(r.passed);
      CHECK(r.pdf_integral == Approx(r.valid_fraction).epsilon(0.01));
    }
  // Reciprocity within the interpolation error: the model is reciprocal, so pair by pair
  // |f(wi,wo) − f(wo,wi)| ≤ err(wi,wo) + err(wo,wi), whose median is about twice the median
  // error; 2.5 leaves room for the skew of the error distribution. (With a reciprocal source
  // this follows from accuracy; it documents how far from reciprocal the tabulation is.)
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<double> asym;
  for (int i = 0; i < 20000; ++i) {
    Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)}), wo = sample_uniform_hemisphere({u(rng), u(rng)});
    if (wi.z < 0.17f || wo.z < 0.17f) continue;
    float a = eval_at(b, wi, wo, 530.f), c = eval_at(b, wo, wi, 530.f), m = eval_at(aniso, wi, wo, 530.f);
    asym.push_back(std::abs(a - c) / m);
  }
  std::sort(asym.begin(), asym.end());
  auto e = test::relative_error(b, aniso, 20000, {530.f}, 4, 0.17f);
  INFO("median asymmetry " << asym[asym.size() / 2] << ", median error " << e.median);
  CHECK(asym[asym.size() / 2] <= 2.5 * e.median);
}

TEST_CASE("acquisition: theta_i evenly spaced in sigma, NDF normalised", "[rgl]") {
  TestAnisoGgx model(0.4f, 0.2f);
  RglTables t = acquire_rgl(model, small());
  REQUIRE(t.theta_i.size() == 6);
  CHECK(t.theta_i.front() == 0.f);
  CHECK(t.theta_i.back() == Approx(kPi / 2));
  Warp2D<0> sigma(t.sigma_w, t.sigma_h, t.sigma, {}, Warp2D<0>::Kind::Table);
  auto mean_sigma = [&](float theta) {  // φ-average, as the acquisition spaced it
    double s = 0;
    for (uint32_t y = 0; y + 1 < t.sigma_h; ++y)
      s += sigma.eval({rgl_theta_to_u(theta), float(y) / (t.sigma_h - 1)}, nullptr);
    return s / (t.sigma_h - 1);
  };
  double total = mean_sigma(t.theta_i.back()) - mean_sigma(0.f);
  for (size_t k = 1; k < t.theta_i.size(); ++k) {
    double step = mean_sigma(t.theta_i[k]) - mean_sigma(t.theta_i[k - 1]);
    CHECK(step == Approx(total / 5).epsilon(0.02));  // linear interpolation of the σ table
  }
  CHECK(sigma.eval({0.f, 0.3f}, nullptr) == Approx(1.f).epsilon(1e-5));  // ∫ D cos θ = 1
  // σ(θ = 0) = 1 and σ decreases towards the horizon for a GGX surface
  CHECK(mean_sigma(kPi / 2) < 0.9);
}

TEST_CASE("acquisition: power iteration recovers the shape of a GGX NDF", "[rgl]") {
  // Dupuy et al. 2015: D ∝ fr(w,w)·cosθ·σ(w). With height-correlated masking G2(w,w) ≠ G1(w),
  // so the eigenvector is not exactly D: ≈ D·(1+Λ)/(1+2Λ), a few percent near the normal.
  test::TestGgxNoNdf no_ndf(0.3f, 0.3f);
  TestAnisoGgx truth(0.3f, 0.3f);
  RglTables a = acquire_rgl(no_ndf, small(false, true));
  RglTables b = acquire_rgl(truth, small(false, true));
  for (uint32_t x = 0; x < a.ndf_w; ++x) {
    float theta = rgl_u_to_theta(float(x) / (a.ndf_w - 1));
    if (theta > 0.8f) break;  // within the lobe (D ≥ 5% of its peak)
    INFO("theta " << theta);
    CHECK(a.ndf[x] == Approx(b.ndf[x]).epsilon(0.1));
  }
}

TEST_CASE("acquisition: luminance weights and the CIE y-bar fit", "[rgl]") {
  CHECK(cie_y_bar(555.f) == Approx(1.0).epsilon(0.01));  // CIE 1931: 1.0 at 555 nm
  // the fit is good to about 1% of the peak: tabulated 0.038 at 450 nm, 0.107 at 650 nm
  CHECK(cie_y_bar(450.f) == Approx(0.038).margin(0.01));
  CHECK(cie_y_bar(650.f) == Approx(0.107).margin(0.01));
  CHECK(cie_y_bar(900.f) < 1e-4);
  TestAnisoGgx model(0.3f, 0.3f);
  RglTables t = acquire_rgl(model, small(false, true));
  // every node: luminance = Σ_k w_k·spectra_k with trapezoid-ȳ weights summing to 1, so for
  // this model (F0 in [0.2, 0.9]) it lies between the smallest and largest band value
  size_t nn = size_t(t.n) * t.n, nb = t.n_bands();
  for (size_t s = 0; s < t.n_phi() * t.n_theta(); ++s)
    for (size_t i = 0; i < nn; ++i) {
      float lo = 1e30f, hi = 0;
      for (size_t k = 0; k < nb; ++k) {
        lo = std::min(lo, t.values[(s * nb + k) * nn + i]);
        hi = std::max(hi, t.values[(s * nb + k) * nn + i]);
      }
      REQUIRE(t.luminance[s * nn + i] >= lo * (1 - 1e-5f));
      REQUIRE(t.luminance[s * nn + i] <= hi * (1 + 1e-5f));
    }
}

TEST_CASE("acquisition: bad settings are clear errors", "[rgl]") {
  TestAnisoGgx model(0.3f, 0.3f);
  CHECK_THROWS_WITH(acquisition_preset("huge", false, false), Catch::Contains("unknown acquisition preset 'huge'"));
  CHECK_THROWS_WITH(acquire_rgl(model, small(false, false, 3)), Catch::Contains("reduction of 1, 2 or 4"));
  AcquisitionSettings s = small();
  s.wavelengths.clear();
  CHECK_THROWS_WITH(acquire_rgl(model, s), Catch::Contains("no wavelengths"));
  s = small();
  s.data_res = 1;
  CHECK_THROWS_AS(acquire_rgl(model, s), Error);
}

namespace {
/// The largest mirror asymmetry |f(wi, wo) − f(wi', wo')| / max(f) of an isotropic file at one
/// incidence θi, where ' negates y (φ → −φ): wo over a θo × φo grid of the upper hemisphere,
/// wi at the azimuth φi (an isotropic file's lookup is relative to φi, so any φi must do).
/// Pairs whose larger value is below `floor` (of the slice's largest) are skipped: there both
/// sides are 0 or at the level of float rounding. Also returns that largest value.
std::pair<double, double> mirror_asymmetry(const Brdf& b, float theta_i, float phi_i, double floor = 1e-4) {
  Vec3 wi = spherical_direction(theta_i, phi_i);
  wi.z = std::max(wi.z, 1e-4f);  // θi = 90°: the acquisition's clamp
  wi = normalize(wi);
  Vec3 wi_m{wi.x, -wi.y, wi.z};
  std::vector<std::array<float, 2>> pairs;
  double peak = 0;
  for (int a = 0; a < 60; ++a)
    for (int k = 0; k < 120; ++k) {
      float theta_o = (a + 0.5f) / 60 * 0.5f * kPi, phi_o = phi_i + (k + 0.5f) / 120 * kPi;
      Vec3 wo = spherical_direction(theta_o, phi_o), wo_m{wo.x, -wo.y, wo.z};
      float f = eval_at(b, wi, wo, 550.f), g = eval_at(b, wi_m, wo_m, 550.f);
      pairs.push_back({f, g});
      peak = std::max({peak, double(f), double(g)});
    }
  double worst = 0;
  for (auto [f, g] : pairs) {
    double m = std::max(f, g);
    if (m > floor * peak) worst = std::max(worst, std::abs(double(f) - g) / m);
  }
  return {worst, peak};
}
}  // namespace

TEST_CASE("acquisition: an isotropic file is mirror-symmetric at every theta_i node", "[rgl]") {
  // y → −y maps an isotropic material onto itself, and the file's tables are symmetric in φ
  // (equal ndf rows; the vndf J·max(0, wi·h)·D/σ with wi in the xz-plane), so only float
  // rounding may break the symmetry: the warp's float CDFs (sums of 32 terms, so ξ to a few
  // 1e-6) times the data's relative slope in ξ (up to ~30 per unit in the cell next to the
  // horizon) is ~1e-4 (measured up to 2.1e-4 at θi = 90°, ~1e-5 elsewhere); 1e-3 leaves a margin.
  // Before the fix the θi = 90° slice divided by a tabulated D that was 0 at the horizon node
  // (cos(π/2) rounds below 0, where the models' D is 0): edge data 250x their neighbours, set
  // by float noise row by row, so between 75° and 90° mirrored pairs differed by 26% (gold)
  // to 100% (one side 0), and the file was up to 340x the model there.
  TestAnisoGgx ggx(0.2f, 0.2f);
  test::TestGgxNoNdf no_ndf(0.2f, 0.2f);
  BrdfPtr gold = make_model("ggx_conductor", ModelParams::parse({"alpha=0.2", "metal=gold"}, "test"));
  for (const Brdf* model : {static_cast<const Brdf*>(&ggx), static_cast<const Brdf*>(&no_ndf), gold.get()}) {
    RglTables t = acquire_rgl(*model, small(false, true));
    RglBrdf b(t, "iso");
    std::vector<float> theta = t.theta_i;  // every node, and half way between nodes
    for (size_t k = 0; k + 1 < t.theta_i.size(); ++k) theta.push_back(0.5f * (t.theta_i[k] + t.theta_i[k + 1]));
    for (float theta_i : theta)
      for (float phi_i : {0.f, 0.7f}) {
        auto [worst, peak] = mirror_asymmetry(b, theta_i, phi_i);
        INFO(model->describe() << ": theta_i " << theta_i * 180 / kPi << " deg, phi_i " << phi_i << ": asymmetry "
                               << worst << " (peak " << peak << ")");
        CHECK(peak > 0.1);
        CHECK(worst < 1e-3);
      }
  }
}
