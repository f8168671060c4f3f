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

TEST_CASE("half-turn symmetry: zero on symmetric inputs, large without it") {
  const std::vector<float> l = {500.f, 600.f};
  // An anisotropic GGX conductor is symmetric under a half turn (its D(h) = D(−h_x, −h_y, h_z)):
  // analytic, so exactly up to float rounding.
  BrdfPtr ggx = make_model("ggx_conductor", ModelParams::parse({"alpha_x=0.05", "alpha_y=0.3"}, "test"));
  HalfTurnSymmetry s = measure_half_turn_symmetry(*ggx, l);
  CHECK(s.pairs > 1000);
  CHECK(s.asymmetry < 1e-5);
  CHECK(s.symmetric());
  HalfTurnSymmetry t = measure_half_turn_symmetry(*tilted_lobe(), l);
  CHECK(t.asymmetry > 10 * kHalfTurnTolerance);
  CHECK_FALSE(t.symmetric());
}

TEST_CASE("a fit of an input without the half-turn symmetry spans the whole circle and keeps its lobe") {
  auto input = tilted_lobe();
  FitOptions o;
  o.preset = "tiny";
  o.progress = false;
  o.validation_pairs = 4096;
  FitResult whole = fit_brdf(*input, o);
  CHECK(whole.report.half_turn_asymmetry > kHalfTurnTolerance);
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
