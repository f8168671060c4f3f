// The lobes' narrowing toward grazing (compress/narrowing.h): the width factor W(θd) measured
// from the data (the glossy stand-in's, whose roughness falls as cos^q θd; none for a lobe of
// constant width or for a diffuse material), the model reading its D at tan θh / W(θd) exactly
// where the fit grid put each node, the sampler against its pdf (chi-square) at normal and
// grazing incidence, and the file (version 5, and version 4 still written without a table;
// a table of the wrong size or out of range refused, naming the file and the field).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/fbrdf_file.h"
#include "compress/narrowing.h"
#include "compress/presets.h"
#include "compress/resample.h"
#include "compress/symmetry.h"
#include "support/chi2.h"
#include "support/fbrdf_bytes.h"
#include "support/test_paths.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

namespace {
const float k550[1] = {550.f};

// An isotropic model with one narrow lobe (GGX-like in tan θh, α = 0.08) and a narrowing table
// falling from 1 to `w_end` at the last θd node.
FactoredModel narrowing_model(float w_end, float rho_d = 0.02f) {
  FactoredModel m;
  m.grid = isotropic_grid(make_grid(32, 16, 16, 8, 16, true));
  m.wavelengths = {450.f, 650.f};
  for (int j = 0; j < m.grid.theta_d.n; ++j) {
    const double x = m.grid.theta_d.node(j) / (kPiD / 2);
    m.grid.narrowing.push_back(float(1.0 - (1.0 - w_end) * x * x));
  }
  for (int b = 0; b < 2; ++b) {
    BandTables t;
    t.rho_d = rho_d;
    t.rho_s = 0.5f + 0.1f * b;
    for (int i = 0; i < m.grid.theta_h.n; ++i) {
      const double tt = std::tan(m.grid.theta_h.node(i)) / 0.08;
      t.D.push_back(float(1.0 / ((1 + tt * tt) * (1 + tt * tt))));
    }
    for (int i = 0; i < m.grid.theta_d.n; ++i) t.F.push_back(1.f + 0.2f * i);
    for (int i = 0; i < m.grid.g.n; ++i) t.G.push_back(i + 1 == m.grid.g.n ? 0.f : float(std::cos(m.grid.g.node(i))));
    m.bands.push_back(t);
  }
  return m;
}
}  // namespace

TEST_CASE("narrowing: measured from the glossy stand-in, whose roughness falls as cos^q of theta_d") {
  // glossy.h: α(θd) = α0·cos(θd)^q (α0 = 0.05, q = 0.5); a GGX lobe's half width in slope is
  // α·√(√2 − 1), so W = tan(hw)/tan(hw0) should read cos(θd)^0.5 where the lobe dominates.
  BrdfPtr glossy = make_model("glossy", ModelParams::parse({}, "test"));
  const GridSpec grid = isotropic_grid(make_preset("default").grid);
  NarrowingEstimate e = estimate_narrowing(*glossy, k550, grid);
  REQUIRE(e.w.size() == size_t(grid.theta_d.n));
  CHECK(e.measured_rows == grid.theta_d.n);
  for (int j = 0; j < grid.theta_d.n; ++j) {
    const double td = grid.theta_d.node(j), want = std::pow(std::cos(td), 0.5) / std::pow(std::cos(grid.theta_d.node(0)), 0.5);
    INFO("theta_d " << td * 180 / kPiD << " deg: W " << e.w[size_t(j)] << ", cos^0.5 " << want << ", half width "
                    << e.half_width[size_t(j)] * 180 / kPiD << " deg");
    // The estimator's θh samples are 7 % of the half width apart near 2° (square-root spacing,
    // 160 over 80°); between them the half maximum is found by linear interpolation, and the
    // lobe's own factors besides D (1/(cos θi cos θo), G2, the base under the coat) move along
    // θh at fixed θd by a few per cent within the half width: 10 % below 80°, 20 % beyond,
    // where 1/cos changes fastest.
    CHECK(std::abs(e.w[size_t(j)] / want - 1) < (td < 80 * kPiD / 180 ? 0.10 : 0.20));
  }
}

TEST_CASE("narrowing: none for a lobe of constant width, nor for a diffuse material") {
  test::TestGgx ggx;
  ggx.ax = ggx.ay = 0.1f;
  ggx.rho_d = SpectrumTable::constant(0.05f);
  const GridSpec grid = isotropic_grid(make_preset("default").grid);
  NarrowingEstimate e = estimate_narrowing(ggx, k550, grid);
  CHECK(e.measured_rows > grid.theta_d.n / 2);
  CHECK(e.w.empty());
  BrdfPtr lambert = make_model("lambertian", ModelParams::parse({}, "test"));
  NarrowingEstimate d = estimate_narrowing(*lambert, k550, grid);
  CHECK(d.measured_rows == 0);
  CHECK(d.w.empty());
}

TEST_CASE("narrowing: the model reads each table entry where the fit grid placed its node") {
  FactoredModel m = narrowing_model(0.2f);
  FactoredBrdf f(m);
  SampleSet s = make_sample_set(m.grid);
  const GridSpec& g = m.grid;
  size_t checked = 0, warped = 0;
  for (size_t k = 0; k < s.size(); k += 3) {
    const size_t node = s.node[k];
    const size_t id = (node / g.phi_d.n) % g.theta_d.n, ih = node / (size_t(g.phi_d.n) * g.theta_d.n * g.phi_h.n);
    const BandTables& t = m.bands[0];
    const float gi = (1 - s.gti[k]) * t.G[s.gi0[k]] + s.gti[k] * t.G[s.gi0[k] + 1u];
    const float go = (1 - s.gto[k]) * t.G[s.go0[k]] + s.gto[k] * t.G[s.go0[k] + 1u];
    const double want = t.rho_d + double(t.rho_s) * t.D[ih] * t.F[id] * gi * go * s.inv_cc[k];
    float got[2];
    f.eval_bands(s.wi[k], s.wo[k], got);
    INFO("node " << node << ": theta_h' node " << ih << ", theta_d node " << id << ", W " << g.narrowing[id]);
    CHECK(got[0] == Approx(want).epsilon(2e-4));  // float lookups of the node's own angles
    ++checked;
    warped += g.narrowing[id] < 0.9f;
  }
  CHECK(checked > 500);
  CHECK(warped > checked / 4);
}

TEST_CASE("narrowing: the sampler matches its pdf (chi-square), at normal and grazing incidence") {
  FactoredBrdf f(narrowing_model(0.15f));
  const Vec3 wis[] = {Vec3{0, 0, 1}, normalize(Vec3{0.7f, 0.2f, 0.6f}), normalize(Vec3{0.97f, 0.1f, 0.2f})};
  for (const Vec3& wi : wis) {
    test::Chi2Options o;
    o.num_tests = 3;
    o.samples = 400000;
    o.integration_res = 60;  // the piecewise-constant density's jumps (test_factored_model.cpp)
    auto r = test::chi2_test_brdf(f, wi, o);
    INFO("wi.z " << wi.z << ": " << r.message);
    CHECK(r.passed);
    CHECK(r.pdf_integral == Approx(r.valid_fraction).epsilon(0.02));
  }
}

TEST_CASE("narrowing: written as version 5 and read back, version 4 without it, bad tables refused") {
  const std::string dir = test::scratch_dir("narrowing_file");
  FactoredModel m = narrowing_model(0.3f);
  const std::string f5 = dir + "/n.fbrdf", f4 = dir + "/plain.fbrdf";
  write_fbrdf(f5, m, Precision::F16, nullptr, "{}");
  FbrdfContents c = read_fbrdf(f5);
  CHECK(c.version == 5);
  CHECK(c.model.grid.narrowing == m.grid.narrowing);
  FactoredModel plain = m;
  plain.grid.narrowing.clear();
  write_fbrdf(f4, plain, Precision::F16, nullptr, "{}");
  CHECK(read_fbrdf(f4).version == 4);
  CHECK(std::filesystem::file_size(f5) == std::filesystem::file_size(f4) + 4 + 4 * m.grid.narrowing.size());
  CHECK(fbrdf_size(m, Precision::F16, nullptr, "{}") == std::filesystem::file_size(f5));
  // The table sits after the 7 axes (24 + 7·16 bytes): its count, then the factors.
  const std::vector<char> bytes = test::file_bytes(f5);
  auto rewrite = [&](size_t at, const void* v, const std::string& name) {
    return test::write_patched_fbrdf(bytes, at, v, dir + "/" + name);
  };
  const size_t table = 24 + 7 * 16;
  const uint32_t wrong_count = 3;
  const float too_wide = 1.5f, nan = std::nanf("");
  const std::string a = rewrite(table, &wrong_count, "count.fbrdf"), b = rewrite(table + 4, &too_wide, "wide.fbrdf"),
                    n = rewrite(table + 8, &nan, "nan.fbrdf");
  CHECK_THROWS_WITH(read_fbrdf(a), Catch::Contains(a) && Catch::Contains("narrowing table has 3 entries"));
  CHECK_THROWS_WITH(read_fbrdf(b), Catch::Contains(b) && Catch::Contains("narrowing factor is 1.5"));
  CHECK_THROWS_WITH(read_fbrdf(n), Catch::Contains(n) && Catch::Contains("narrowing factor"));
}
