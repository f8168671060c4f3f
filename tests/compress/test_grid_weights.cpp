// Grid axes (compress/grid.h), resampling masks (compress/resample.h) and the fit weights
// (compress/weights.h) against their definitions in METHOD.md.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/angles.h"
#include "compress/presets.h"
#include "compress/resample.h"
#include "compress/weights.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

TEST_CASE("axes: node positions, interpolation, periodic wrap, square-root spacing") {
  GridSpec g = make_grid(45, 10, 45, 90, 45, false);
  CHECK(g.theta_h.node(0) == Approx(0.5 * kPiD / 2 / 45));
  CHECK(g.phi_d.node(89) == Approx(kPiD * 89.5 / 90));
  CHECK(g.g.node(0) == 0.0);
  CHECK(g.g.node(44) == Approx(kPiD / 2));
  Lerp l = g.theta_h.lerp(float(g.theta_h.node(7)));
  CHECK(((l.i0 == 7 && l.t < 1e-4f) || (l.i1 == 7 && l.t > 1 - 1e-4f)));
  l = g.theta_h.lerp(float(0.5 * (g.theta_h.node(3) + g.theta_h.node(4))));
  CHECK(l.i0 == 3);
  CHECK(l.t == Approx(0.5f).epsilon(1e-4));
  // φh wraps with period π: just below π lies between the last node and the first.
  l = g.phi_h.lerp(kPi - 1e-3f);
  CHECK(l.i0 == 9);
  CHECK(l.i1 == 0);
  Lerp a = g.phi_h.lerp(0.3f), b = g.phi_h.lerp(0.3f + kPi), c = g.phi_h.lerp(0.3f - kPi);
  CHECK(a.i0 == b.i0);
  CHECK(a.i0 == c.i0);
  CHECK(a.t == Approx(b.t).margin(1e-4));
  // Ends clamp.
  CHECK(g.theta_d.lerp(0.f).t == 0.f);
  CHECK(g.theta_d.lerp(2.f).i0 == 44);
  // Square root: θ = (π/2)·u², nodes crowd at the pole.
  GridSpec s = make_grid(64, 8, 8, 8, 8, true);
  CHECK(s.theta_h.node(0) == Approx(kPiD / 2 * std::pow(0.5 / 64, 2)));
  CHECK(s.theta_h.cell_width(0) == Approx(s.theta_h.cell_width(63) / 127));  // 1 : (2n − 1)
  double sum = 0;
  for (int i = 0; i < 64; ++i) sum += s.theta_h.cell_width(i);
  CHECK(sum == Approx(kPiD / 2));
}

TEST_CASE("sample set: horizon and grazing masks, volume form") {
  GridSpec g = make_grid(12, 6, 12, 12, 12, false);
  SampleSet s = make_sample_set(g);
  CHECK(s.size() + s.geometry.below_horizon + s.geometry.grazing == g.size());
  CHECK(s.geometry.below_horizon > 0);
  for (size_t j = 0; j < s.size(); ++j) {
    REQUIRE(s.wi[j].z >= kGrazingCos);
    REQUIRE(s.wo[j].z >= kGrazingCos);
  }
  // wV·wI at the first sample against METHOD.md's formula (uniform axes: no cell factor).
  size_t j = 0;
  HalfDiff a = dirs_to_half_diff(s.wi[j], s.wo[j]);
  double expect = 4 * std::sin(a.theta_h) * std::sin(a.theta_d) * std::cos(a.theta_d) * s.wi[j].z * s.wo[j].z;
  CHECK(s.wvi[j] == Approx(expect).epsilon(1e-4));
}

TEST_CASE("compressive weight and the reference value") {
  WeightParams wp;
  CHECK(compressive_weight(0.0, wp) == 1.0);
  // x = 1: f(1) = (1 − e^{−ln 2})/ln 2 = 0.5/ln 2; wC = (0.5/ln 2)^1.4.
  CHECK(compressive_weight(1.0, wp) == Approx(std::pow(0.5 / std::log(2.0), 1.4)).epsilon(1e-12));
  // Large x: wC → (1/(αx))^p, decreasing.
  CHECK(compressive_weight(100.0, wp) == Approx(std::pow(1.0 / (std::log(2.0) * 100.0), 1.4)).epsilon(1e-9));
  double prev = 2;
  for (double x = 0.01; x < 1e4; x *= 3) {
    double w = compressive_weight(x, wp);
    CHECK(w < prev);
    prev = w;
  }
  // ρ̄ is the median of wV·wI·ρ* over the valid samples.
  GridSpec g = make_grid(8, 4, 8, 8, 8, false);
  SampleSet s = make_sample_set(g);
  std::vector<float> v(s.size());
  for (size_t j = 0; j < v.size(); ++j) v[j] = float(j % 5);
  v[0] = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> p;
  for (size_t j = 1; j < v.size(); ++j) p.push_back(s.wvi[j] * v[j]);
  std::nth_element(p.begin(), p.begin() + p.size() / 2, p.end());
  CHECK(reference_value(s, v.data()) == Approx(p[p.size() / 2]));
  std::vector<float> w;
  compute_weights(s, v.data(), wp, w);
  CHECK(w[0] == 0.f);
  // All-zero band: ρ̄ falls back to 1, weights = wV·wI.
  std::vector<float> z(s.size(), 0.f);
  CHECK(reference_value(s, z.data()) == 1.0);
}

TEST_CASE("the log-error weight and its floor") {
  // w = wV·c²/(ε + ρ*·c)², c = cos θi cos θo (weights.h; wvi = wV·c): ε = 1 by default.
  GridSpec g = make_grid(8, 4, 8, 8, 8, false);
  SampleSet s = make_sample_set(g);
  std::vector<float> v(s.size());
  for (size_t j = 0; j < v.size(); ++j) v[j] = 0.05f * float(j % 7);
  for (double eps : {1.0, 0.1}) {
    WeightParams wp;
    wp.log_error = true;
    wp.log_floor = eps;
    std::vector<float> w;
    compute_weights(s, v.data(), wp, w);
    for (size_t j = 0; j < s.size(); j += 97) {
      const double c = double(s.wi[j].z) * s.wo[j].z, x = eps + double(v[j]) * c;
      CHECK(w[j] == Approx(s.wvi[j] * c / (x * x)).epsilon(1e-5));
    }
  }
}

TEST_CASE("resampling counts value masks per band") {
  test::TestGgx base;
  test::EditedBrdf e(base, [](const Vec3& wi, const Vec3&, float l, float v) {
    if (l < 500.f) return wi.x > 0.3f ? -v - 1.f : v;
    return wi.x > 0.3f ? std::numeric_limits<float>::infinity() : v;
  });
  auto r = resample(e, make_grid(8, 4, 8, 8, 8, true), std::vector<float>{450.f, 550.f}, false);
  CHECK(r.masked[0].negative > 0);
  CHECK(r.masked[0].inf == 0);
  CHECK(r.masked[1].inf == r.masked[0].negative);
  size_t nan0 = 0;
  for (size_t j = 0; j < r.samples.size(); ++j) nan0 += std::isnan(r.band(0)[j]);
  CHECK(nan0 == r.masked[0].negative);
  CHECK_THROWS(resample(base, make_grid(8, 4, 8, 8, 8, true), {}, false));  // no bands, no λ
}
