// Spectral bases for every table of an isotropic fit (compress.cpp, fit_spectral_bases; a
// version 8 file): F, G and Q held by a few shapes shared by the bands, coefficients in f16. On
// many bands the file is much smaller than with those tables per band, the error barely moves,
// and the model in memory is exactly what the file stores.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "brdf/measured_writer.h"
#include "brdf/model_registry.h"
#include "compress/compress.h"
#include "compress/presets.h"
#include "compress/spectral_basis.h"
#include "support/test_paths.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

namespace {
// A red plastic (a coloured base under a smooth coat) at 40 bands over 400–790 nm.
FitResult fit_plastic(int f_rank, int q_rank) {
  static BrdfPtr plastic = make_model(
      "plastic", ModelParams::parse({"albedo=0.05,0.08,0.1,0.3,0.7,0.75", "wavelengths=380,450,520,580,640,800", "alpha=0.08"},
                                    "test"));
  FitOptions o;
  o.preset = "default";
  o.progress = false;
  o.validation_pairs = 4096;
  for (int i = 0; i < 40; ++i) o.wavelengths.push_back(400.f + 10.f * float(i));
  o.f_max_rank = f_rank;
  o.q_max_rank = q_rank;
  return fit_brdf(*plastic, o);
}
}  // namespace

TEST_CASE("an isotropic fit of 40 bands holds F, G and Q by spectral bases: far fewer bytes, the same error, the file as in memory") {
  const FitResult with = fit_plastic(-1, -1), without = fit_plastic(0, 0);
  const int cap = make_preset("default").isotropic_max_rank;
  REQUIRE(cap > 0);
  for (const LobeBases& lb : with.bases) {
    CHECK(lb.d.rank >= 1);
    CHECK(lb.d.rank <= cap);
    CHECK(lb.f.rank >= 1);
    CHECK(lb.f.rank <= cap);
    CHECK(lb.g.rank >= 1);
    CHECK(lb.g.rank <= cap);
  }
  CHECK(with.bases[0].q.rank >= 1);
  CHECK(without.bases[0].f.rank == 0);
  CHECK(without.bases[0].g.rank == 0);  // a G of elevation: per band unless F or Q take bases
  // Per band, 40 bands of F (44 nodes), G and Q (16) take 40 · (92 + 36 + 36) = 6.6 kB per lobe
  // at f16; rank-4 bases of each take under 2 kB. So the file falls by at least a third.
  const std::string dir = test::scratch_dir("spectral_bases");
  save_fit(with, dir + "/with.fbrdf");
  save_fit(without, dir + "/without.fbrdf");
  const auto bytes_with = std::filesystem::file_size(dir + "/with.fbrdf"),
             bytes_without = std::filesystem::file_size(dir + "/without.fbrdf");
  INFO("bytes " << bytes_with << " against " << bytes_without << "; log-RMSE " << with.report.errors.overall.log_rmse
                << " against " << without.report.errors.overall.log_rmse);
  CHECK(read_fbrdf(dir + "/with.fbrdf").version == 8);
  CHECK(read_fbrdf(dir + "/without.fbrdf").version == 6);
  CHECK(double(bytes_with) < 0.67 * double(bytes_without));
  // Each basis keeps every band's table within the rank tolerance (2e-3 relative) unless the
  // cap binds, and the re-fits after each projection rebalance ρs, ρd and the tables still
  // free; on the stand-ins measured (presets.cpp) the log-RMSE moved by at most 6 %. Allow 15 %.
  CHECK(with.report.errors.overall.log_rmse <= 1.15 * without.report.errors.overall.log_rmse);
  // The model the fit holds is the file's to the bit (coefficients, ρd and ρs rounded as stored).
  BrdfPtr loaded = load_fbrdf(dir + "/with.fbrdf");
  std::vector<float> a(40), b(40);
  for (const auto& [wi, wo] : {std::pair{Vec3{0.3f, 0.2f, 0.93f}, Vec3{-0.25f, -0.2f, 0.947f}},
                               std::pair{Vec3{0.96f, 0.f, 0.28f}, Vec3{-0.96f, 0.f, 0.28f}},
                               std::pair{Vec3{0.f, 0.f, 1.f}, Vec3{0.6f, 0.f, 0.8f}}}) {
    with.brdf->eval_bands(normalize(wi), normalize(wo), a);
    loaded->eval_bands(normalize(wi), normalize(wo), b);
    for (int k = 0; k < 40; ++k) CHECK(a[size_t(k)] == b[size_t(k)]);
  }
}

TEST_CASE("a weighted spectral basis spends its rank where the weights are, and with a band's own constant weight is the unweighted one") {
  // 24 bands of 20 entries: entries 0-9 are two shapes in proportions that change from band to
  // band (rank 2), entries 10-19 unstructured (full rank) and as large. Bases of rank 2.
  const size_t nb = 24, ne = 20;
  std::vector<std::vector<float>> tables(nb, std::vector<float>(ne));
  uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  for (size_t b = 0; b < nb; ++b)
    for (size_t e = 0; e < ne; ++e)
      tables[b][e] = e < 10 ? std::sin(0.3f * float(e + 1)) * float(b + 1) / 24.f + std::cos(0.2f * float(e)) * float(nb - b) / 24.f
                            : 2.f * next();
  std::vector<std::vector<double>> heavy(nb, std::vector<double>(ne)), per_band(nb, std::vector<double>(ne));
  for (size_t b = 0; b < nb; ++b) {
    double n2 = 0;
    for (float v : tables[b]) n2 += double(v) * v;
    for (size_t e = 0; e < ne; ++e) {
      heavy[b][e] = e < 10 ? 1.0 : 0.0;
      per_band[b][e] = 1.0 / n2;  // the unit-norm rows' own objective
    }
  }
  const DBasis plain = fit_table_basis(tables, 2, 0.0, false, true);
  const DBasis weighted = fit_table_basis(tables, 2, 0.0, false, true, false, &heavy);
  const DBasis same = fit_table_basis(tables, 2, 0.0, false, true, false, &per_band);
  REQUIRE(plain.rank == 2);
  REQUIRE(weighted.rank == 2);
  REQUIRE(same.rank == 2);
  double err_plain = 0, err_weighted = 0, diff_same = 0, scale = 0;
  for (size_t b = 0; b < nb; ++b) {
    const auto p = reconstruct_d(plain, b, true), w = reconstruct_d(weighted, b, true), s = reconstruct_d(same, b, true);
    for (size_t e = 0; e < ne; ++e) {
      if (e < 10) {
        err_plain += std::pow(double(p[e]) - tables[b][e], 2);
        err_weighted += std::pow(double(w[e]) - tables[b][e], 2);
      }
      diff_same += std::pow(double(s[e]) - p[e], 2);
      scale += double(tables[b][e]) * tables[b][e];
    }
  }
  INFO("weighted entries' misfit: unweighted basis " << err_plain << ", weighted " << err_weighted
                                                      << "; per-band weights against unweighted " << diff_same);
  // The weighted entries are two shapes exactly: a rank-2 basis weighted to them fits them but
  // for what the floor's weight on the others (1e-3 of the band's mean, spectral_basis.cpp)
  // trades against them, of the order of that weight squared; the unweighted basis spends its
  // rows on both halves alike.
  CHECK(err_weighted < 1e-3 * err_plain);
  // A band's own constant weight is the unit-norm rows' objective, whose optimum the SVD is:
  // alternating least squares from it stays there (to its stopping rule, 1e-6 of the sum).
  CHECK(diff_same < 1e-6 * scale);
  // With weights the rank is the smallest that keeps every band's weighted misfit within tol:
  // one row where anything goes, the cap where nothing is enough, and no more rows for a looser
  // bound.
  CHECK(fit_table_basis(tables, 4, 1e30, false, true, false, &heavy).rank == 1);
  CHECK(fit_table_basis(tables, 4, 0.0, false, true, false, &heavy).rank == 4);
  int previous = 5;
  for (double tol : {1e-8, 1e-4, 1e-2, 1.0}) {
    const int r = fit_table_basis(tables, 4, tol, false, true, false, &heavy).rank;
    CHECK(r <= previous);
    previous = r;
  }
}

TEST_CASE("two lobes of a coloured plastic over 195 bands keep to spectral bases of rank 4") {
  // The RGL acquisition of the red plastic (the database preset: 195 bands over 360-1000 nm),
  // fitted at `default`. Before the further lobes' F floor and the weighted projection
  // (fitter.h, further_lobe_f_floor; spectral_fit.cpp, entry_weights) two lobes read log-RMSE
  // 0.155 with the bases where one read 0.037: in the bands where the base's colour changes,
  // the second lobe took ρs 1e6 and F 6e-8 at normal incidence, which neither f16 nor a basis
  // holds. Measured now: two lobes 0.025, one 0.035.
  const std::string dir = test::scratch_dir("spectral_bases_195");
  const BrdfPtr file = test::red_plastic_file(dir);
  REQUIRE(file->bands().size() == 195);
  auto fit = [&](int lobes, bool bases) {
    FitOptions o;
    o.preset = "default";
    o.progress = false;
    o.validation_pairs = 8192;
    o.lobes = lobes;
    o.band_tol = 0;  // every band, as the bases over 195 bands are what is tested
    if (!bases) o.f_max_rank = o.q_max_rank = 0;
    return fit_brdf(*file, o);
  };
  const FitResult two = fit(2, true), two_per_band = fit(2, false), one = fit(1, true);
  const double e2 = two.report.errors.overall.log_rmse, e2p = two_per_band.report.errors.overall.log_rmse,
               e1 = one.report.errors.overall.log_rmse;
  INFO("log-RMSE: two lobes " << e2 << " (F and Q per band " << e2p << "), one " << e1);
  REQUIRE(two.model.lobes() == 2);
  for (const LobeBases& lb : two.bases) {
    CHECK(lb.d.rank >= 1);
    CHECK(lb.f.rank >= 1);
  }
  // The bases cost two lobes what they cost one stand-in elsewhere (the 40-band case above:
  // 15 % allowed), and the second lobe pays for itself as the selection asks (kLobeGain).
  CHECK(e2 <= 1.15 * e2p);
  CHECK(e2 < (1 - kLobeGain) * e1);
  // So the selection keeps two, after its re-check over every band (compress.cpp, choose_lobes).
  const FitResult chosen = fit(0, true);
  CHECK(chosen.model.lobes() == 2);
  CHECK(chosen.report.lobe_recheck.empty());
}
