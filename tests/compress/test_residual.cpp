// The residual table (compress/factored_model.h, ResidualTable; its fit: compress/residual.h):
// the fit recovers a known correction of a model from data on the fit grid; the .fbrdf file
// carries it as version 7 (f32 exactly, f16 to its rounding; a model without one is still
// written as version 6 or older), facet's reader and sdk/fbrdf.h refuse a bad residual section
// naming the file and the field. sdk/fbrdf.h's evaluation of version 7 against facet's:
// tests/sdk/test_sdk_reader.cpp (synthetic cases and the fine preset's fits).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include "brdf/angles.h"
#include "brdf/vec.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "compress/resample.h"
#include "compress/residual.h"
#include "sdk/fbrdf.h"
#include "support/fbrdf_bytes.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;

namespace {
// One anisotropic lobe over a base, two bands, on a small grid.
FactoredModel base_model() {
  FactoredModel m;
  m.grid = make_grid(16, 8, 12, 6, 8, true, 4);
  m.wavelengths = {450.f, 650.f};
  const GridSpec& g = m.grid;
  for (int b = 0; b < 2; ++b) {
    BandTables t;
    t.rho_d = 0.05f + 0.03f * b;
    t.rho_s = 0.6f;
    for (int i = 0; i < g.theta_h.n; ++i)
      for (int j = 0; j < g.phi_h.n; ++j) {
        const double th = g.theta_h.node(i), a = 0.3 + 0.1 * std::cos(2 * g.phi_h.node(j));
        t.D.push_back(float(std::exp(-std::pow(std::tan(th) / a, 2)) / (a * a)));
      }
    for (int i = 0; i < g.theta_d.n; ++i) t.F.push_back(float(0.5 + 0.5 * std::pow(g.theta_d.node(i) / (kPiD / 2), 4)));
    for (int i = 0; i < g.g.n; ++i)
      for (int j = 0; j < g.g_phi.n; ++j) t.G.push_back(i + 1 == g.g.n ? 0.f : float(std::cos(g.g.node(i))));
    project_g_shape(t.G, g);
    m.bands.push_back(t);
  }
  return m;
}

// A smooth residual of rank 2 on the 6 × 4 × 5 × 4 residual grid: band b's log factor
// 0.6·cos(2θh')·sin(θd) ± 0.3·(sin(2θh')·cos φh + 0.5·sin θd·cos φd), its azimuths fading at
// their poles as a function on the sphere must (a correction as large as a factor 2).
ResidualTable known_residual(const GridSpec& g) {
  ResidualTable r = residual_axes(g, 6, 4, 5, 4);
  r.rank = 2;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i < r.theta_h.n; ++i)
      for (int j = 0; j < r.phi_h.n; ++j)
        for (int k = 0; k < r.theta_d.n; ++k)
          for (int l = 0; l < r.phi_d.n; ++l)
            r.basis.push_back(row == 0 ? float(std::cos(2 * r.theta_h.node(i)) * std::sin(r.theta_d.node(k)))
                                       : float(std::sin(2 * r.theta_h.node(i)) * std::cos(r.phi_h.node(j)) +
                                               0.5 * std::sin(r.theta_d.node(k)) * std::cos(r.phi_d.node(l))));
  r.coeffs = {0.6f, 0.3f, 0.6f, -0.3f};
  return r;
}

Vec3 dir(double th, double ph) { return {float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th))}; }

// The largest |ln(a/b)| of two models' bands over random pairs with θh < 30° and θd < 45°
// (wherever φh and φd): every residual node around such a pair lies where the fit grid has
// samples (θh' ≤ 30.6°, θd ≤ 45° at the corners: both directions above the horizon).
double worst_log_ratio(const Brdf& a, const Brdf& b, int pairs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int n = 0; n < pairs; ++n) {
    HalfDiff hd;
    hd.theta_h = float(u(rng) * 30 * kPiD / 180);
    hd.phi_h = float(2 * kPiD * u(rng));
    hd.theta_d = float(u(rng) * 45 * kPiD / 180);
    hd.phi_d = float(2 * kPiD * u(rng));
    Vec3 wi, wo;
    half_diff_to_dirs(hd, wi, wo);
    float x[2], y[2];
    a.eval_bands(wi, wo, x);
    b.eval_bands(wi, wo, y);
    for (int k = 0; k < 2; ++k)
      if (x[k] > 0 && y[k] > 0) worst = std::max(worst, std::abs(std::log(double(x[k]) / y[k])));
  }
  return worst;
}
}  // namespace

TEST_CASE("residual: the fit recovers a known correction from data on the fit grid") {
  const FactoredModel base = base_model();
  FactoredModel truth_m = base;
  truth_m.residual = known_residual(base.grid);
  const FactoredBrdf model(base), truth(truth_m);
  Resampled data = resample(truth, base.grid, {}, false);
  ResidualSpec spec;
  spec.theta_h = 6, spec.phi_h = 4, spec.theta_d = 5, spec.phi_d = 4;
  spec.max_rank = 4;
  spec.rank_tol = 1e-4;
  spec.floor = 1e-6;  // the ratio itself: the base is nowhere near 0 on the grid
  spec.lambda = 1e-3;  // light smoothing (the shipped 0.1: below)
  ResidualFit fit = fit_residual(model, data, spec, false);
  FactoredModel fitted_m = base;
  fitted_m.residual = fit.table;
  const FactoredBrdf fitted(fitted_m);
  // The truth lies in the fit's space (the same axes, rank 2), so what is left where samples
  // pin every node around a pair is the smoothing's pull: λ = 1e-3 of the mean diagonal times
  // the Laplacian of the table (below 0.3 in the log on this coarse grid), over a node's own
  // diagonal, which the volume form sin θh makes ~20x below the mean at the first θh' node:
  // about 0.006 in the log; 0.01.
  const double before = worst_log_ratio(model, truth, 3000), after = worst_log_ratio(fitted, truth, 3000);
  INFO("worst |ln(model / truth)| at theta_h < 30, theta_d < 45 deg: " << before << " without the residual, " << after << " with it; rank "
                                                   << fit.table.rank << ", misfit " << fit.e_before << " -> " << fit.e_after);
  CHECK(before > 0.3);  // the check can fail: the correction is large
  CHECK(after < 0.01);
  CHECK(fit.table.rank == 2);
  CHECK(fit.e_after < 1e-3 * fit.e_before);
  // The shipped smoothing (λ = 0.1, residual.h: what generalises off the grid on measured
  // files) pulls the table toward its neighbours' mean by ~100x more: it must still remove
  // most of the correction (measured: 0.085 of 0.56 left).
  spec.lambda = ResidualSpec{}.lambda;
  FactoredModel smooth_m = base;
  smooth_m.residual = fit_residual(model, data, spec, false).table;
  const double smooth = worst_log_ratio(FactoredBrdf(smooth_m), truth, 3000);
  INFO("at the shipped smoothing: " << smooth);
  CHECK(smooth < 0.25 * before);
  CHECK(smooth > after);  // and the smoothing is what moved it
}

TEST_CASE("residual: written as version 7 and read back, version 6 without it, a bad section refused") {
  const std::string dir = test::scratch_dir("residual_file");
  FactoredModel m = base_model();
  m.residual = known_residual(m.grid);
  const std::string f7 = dir + "/r.fbrdf", f7h = dir + "/r16.fbrdf", f4 = dir + "/plain.fbrdf";
  write_fbrdf(f7, m, Precision::F32, nullptr, "{}");
  write_fbrdf(f7h, m, Precision::F16, nullptr, "{}");
  FbrdfContents c = read_fbrdf(f7);
  CHECK(c.version == 7);
  CHECK(c.model.residual.basis == m.residual.basis);
  CHECK(c.model.residual.coeffs == m.residual.coeffs);
  CHECK(c.model.residual.phi_d.n == 4);
  CHECK(fbrdf_size(m, Precision::F32, nullptr, "{}") == std::filesystem::file_size(f7));
  CHECK(fbrdf_size(m, Precision::F16, nullptr, "{}") == std::filesystem::file_size(f7h));
  FactoredModel plain = m;
  plain.residual = {};
  write_fbrdf(f4, plain, Precision::F32, nullptr, "{}");
  CHECK(read_fbrdf(f4).version == 4);
  // Version 7 adds the narrowing count (0), the diffuse shape's count (0) and the section:
  // rank, 4 axes, 2 rows of 6·4·5·4 entries, 2 × 2 coefficients.
  const size_t section = 4 + 4 * 16 + 2 * 4 * (6 * 4 * 5 * 4) + 4 * 4;
  CHECK(std::filesystem::file_size(f7) == std::filesystem::file_size(f4) + 4 + 4 + section);
  // facet's model and the header evaluate it alike, and the residual is in the value.
  const FactoredBrdf mine(c.model), without(plain);
  fbrdf::Material sdk(f7), sdk16(f7h);
  CHECK(sdk.version() == 7u);
  const FactoredBrdf mine16(read_fbrdf(f7h).model);
  const Vec3 wi{0.5f, 0.2f, 0.8426f}, wo{-0.3f, -0.4f, 0.866f};
  float a[2], b[2], h[2], s[2];
  mine.eval_bands(wi, wo, a);
  without.eval_bands(wi, wo, b);
  mine16.eval_bands(wi, wo, h);
  sdk.eval_bands({wi.x, wi.y, wi.z}, {wo.x, wo.y, wo.z}, s);
  CHECK(s[0] == a[0]);
  CHECK(s[1] == a[1]);
  CHECK(std::abs(std::log(a[0] / b[0])) > 0.05);
  for (int k = 0; k < 2; ++k)  // f16 rows: 2^-11 of the largest entry per row, two rows
    CHECK(std::abs(std::log(h[k] / a[k])) < 2 * 0.6 * 2.0 / 2048 + 1e-6);

  // Refusals, by facet's reader and by the header, naming the file and the field.
  const std::vector<char> bytes = test::file_bytes(f7);
  const size_t at = bytes.size() - 8 - section;  // the section's first byte: its rank
  auto both_refuse = [&](const std::string& path, const std::string& what) {
    INFO(path << ": expected a message containing '" << what << "'");
    std::string facet_msg, sdk_msg;
    try {
      read_fbrdf(path);
    } catch (const std::exception& e) {
      facet_msg = e.what();
    }
    try {
      fbrdf::Material x(path);
    } catch (const std::exception& e) {
      sdk_msg = e.what();
    }
    INFO("facet: " << facet_msg << "\nsdk: " << sdk_msg);
    CHECK(facet_msg.find(path) != std::string::npos);
    CHECK(facet_msg.find(what) != std::string::npos);
    CHECK(sdk_msg.find(path) != std::string::npos);
    CHECK(sdk_msg.find(what) != std::string::npos);
  };
  const uint32_t zero = 0, big = 65;
  both_refuse(test::write_patched_fbrdf(bytes, at, &zero, dir + "/rank0.fbrdf"), "residual rank 0");
  both_refuse(test::write_patched_fbrdf(bytes, at, &big, dir + "/rank65.fbrdf"), "residual rank 65");
  const uint8_t periodic_th[4] = {1, 0, 1, 0};  // θh' made periodic (square root, cell centres)
  both_refuse(test::write_patched_fbrdf(bytes, at + 4 + 4, periodic_th, dir + "/periodic.fbrdf"), "residual axis theta_h");
  const float nan = std::nanf("");
  both_refuse(test::write_patched_fbrdf(bytes, at + 4 + 64 + 8, &nan, dir + "/nan.fbrdf"), "residual basis row 0");
  const uint32_t huge_axis = 4096;  // 4096 × 4 × 5 × 4 nodes: more than the file holds
  both_refuse(test::write_patched_fbrdf(bytes, at + 4, &huge_axis, dir + "/huge.fbrdf"), "truncated or corrupt");
  // A truncated file.
  std::vector<char> cut(bytes.begin(), bytes.end() - 40);
  std::ofstream(dir + "/cut.fbrdf", std::ios::binary).write(cut.data(), std::streamsize(cut.size()));
  both_refuse(dir + "/cut.fbrdf", "truncated or corrupt");
}
