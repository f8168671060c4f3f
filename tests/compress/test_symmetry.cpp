// The half-turn symmetry taken from the data (compress/symmetry.h): measured zero on symmetric
// inputs, large on an input without it; a fit of such an input spans the whole circle in φh
// and keeps its lobe where it is, while the folded fit (period π) averages it with its image.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/angles.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/compress.h"
#include "compress/symmetry.h"

using namespace facet;
using namespace facet::compress;

namespace {
// A factored model over the whole circle: a lobe at (θh 0.35, φh 1.0) and nothing at its
// half-turn image (φh 1.0 + π), over a small diffuse floor.
std::shared_ptr<FactoredBrdf> tilted_lobe() {
  FactoredModel m;
  m.grid = make_grid(24, 24, 16, 8, 8, false, 1);
  m.grid.phi_h.hi = float(2 * kPiD);
  m.wavelengths = {500.f, 600.f};
  for (int b = 0; b < 2; ++b) {
    BandTables t;
    t.rho_d = 0.05f;
    t.rho_s = 1.f;
    for (int i = 0; i < m.grid.theta_h.n; ++i)
      for (int j = 0; j < m.grid.phi_h.n; ++j) {
        double th = m.grid.theta_h.node(i), ph = m.grid.phi_h.node(j);
        t.D.push_back(float(3.0 * std::exp(-(th - 0.35) * (th - 0.35) / 0.02 - (1 - std::cos(ph - 1.0)) / 0.1)));
      }
    t.F.assign(size_t(m.grid.theta_d.n), 1.f);
    for (int i = 0; i < m.grid.g.n; ++i) t.G.push_back(i + 1 == m.grid.g.n ? 0.f : float(std::cos(m.grid.g.node(i))));
    m.bands.push_back(t);
  }
  return std::make_shared<FactoredBrdf>(m);
}

float at(const Brdf& f, float phi_h) {
  HalfDiff a{0.35f, phi_h, 0.3f, 0.5f};
  Vec3 wi, wo;
  half_diff_to_dirs(a, wi, wo);
  float v[2];
  f.eval_bands(wi, wo, v);
  return v[0];
}
}  // namespace

TEST_CASE("symmetries from the data: isotropy and the half turn, zero where they hold, large where not") {
  const std::vector<float> l = {500.f, 600.f};
  // An anisotropic GGX conductor is symmetric under a half turn (its D(h) = D(−h_x, −h_y, h_z))
  // but not isotropic; analytic, so exactly up to float rounding.
  BrdfPtr ggx = make_model("ggx_conductor", ModelParams::parse({"alpha_x=0.05", "alpha_y=0.3"}, "test"));
  Symmetry s = measure_symmetry(*ggx, l);
  CHECK(s.pairs > 1000);
  CHECK(s.half_turn < 1e-5);
  CHECK(s.half_turn_symmetric());
  CHECK(s.rotation > 10 * kIsotropyTolerance);
  CHECK_FALSE(s.isotropic());
  BrdfPtr iso = make_model("plastic", ModelParams::parse({"alpha=0.1"}, "test"));
  Symmetry i = measure_symmetry(*iso, l);
  CHECK(i.rotation < 1e-5);
  CHECK(i.isotropic());
  Symmetry t = measure_symmetry(*tilted_lobe(), l);
  CHECK(t.half_turn > 2 * kHalfTurnTolerance);
  // The glossy stand-in, whose grazing peak is 10⁴–10⁶ on a 0.01-rad width: isotropic all the
  // same (float rounding of the rotated pairs must not read as anisotropy).
  Symmetry g = measure_symmetry(*make_model("glossy", ModelParams::parse({}, "test")), l);
  CHECK(g.isotropic());
  CHECK_FALSE(t.half_turn_symmetric());
  BrdfPtr tilted = make_model("tilted_conductor", ModelParams::parse({}, "test"));
  Symmetry tc = measure_symmetry(*tilted, l);
  INFO("tilted_conductor: half-turn asymmetry " << tc.half_turn);
  CHECK_FALSE(tc.half_turn_symmetric());
}

TEST_CASE("an isotropic input is fitted without azimuth in D and G") {
  BrdfPtr iso = make_model("plastic", ModelParams::parse({"alpha=0.1"}, "test"));
  FitOptions o;
  o.preset = "tiny";
  o.progress = false;
  o.validation_pairs = 4096;
  o.wavelengths = {500.f, 600.f};
  FitResult r = fit_brdf(*iso, o);
  CHECK(r.model.grid.phi_h.n == 1);
  CHECK(r.model.grid.g_phi.n == 1);
  o.detect_symmetry = false;
  FitResult full = fit_brdf(*iso, o);
  CHECK(full.model.grid.phi_h.n == make_preset("tiny").grid.phi_h.n);
  // The same error for fewer bytes: isotropic data need no azimuth (the error within 10 % of
  // the azimuthal fit's, whose extra columns carry nothing but the fit's noise). D holds a 12th
  // of the entries; the file, whose fixed part (header, report, per-band scalars) dominates at
  // two bands, is still smaller.
  CHECK(r.model.bands[0].D.size() * 12 == full.model.bands[0].D.size());
  CHECK(r.report.output_bytes < full.report.output_bytes);
  CHECK(r.report.errors.overall.nrmse < 1.1 * full.report.errors.overall.nrmse);
}

TEST_CASE("a fit of an input without the half-turn symmetry spans the whole circle and keeps its lobe") {
  auto input = tilted_lobe();
  FitOptions o;
  o.preset = "tiny";
  o.progress = false;
  o.validation_pairs = 4096;
  FitResult whole = fit_brdf(*input, o);
  CHECK(whole.report.half_turn_asymmetry > kHalfTurnTolerance);
  CHECK(whole.report.rotation_asymmetry > kIsotropyTolerance);
  CHECK(whole.model.grid.phi_h.hi == Approx(2 * kPiD));
  CHECK(whole.model.grid.phi_h.n == 2 * make_preset("tiny").grid.phi_h.n);
  o.detect_symmetry = false;
  FitResult folded = fit_brdf(*input, o);
  CHECK(folded.model.grid.phi_h.hi == Approx(kPiD));
  // At the lobe and at its half-turn image: the input reads lobe/floor ≈ 10²; the whole-circle
  // fit keeps that contrast (within a factor 2: the tiny grid's interpolation of the lobe), the
  // folded one cannot tell the two apart (ratio 1: D(φh) = D(φh + π)).
  const float lobe = at(*input, 1.f), image = at(*input, 1.f + kPi);
  REQUIRE(lobe > 20 * image);
  const float rw = at(*whole.brdf, 1.f) / at(*whole.brdf, 1.f + kPi);
  const float rf = at(*folded.brdf, 1.f) / at(*folded.brdf, 1.f + kPi);
  CHECK(rw > 0.5f * lobe / image);
  CHECK(rf == Approx(1.f).epsilon(0.05));
  CHECK(whole.report.errors.overall.nrmse < 0.5 * folded.report.errors.overall.nrmse);
}
