// Spectral bases for every table of an isotropic fit (compress.cpp, fit_spectral_bases; a
// version 8 file): F, G and Q held by a few shapes shared by the bands, coefficients in f16. On
// many bands the file is much smaller than with those tables per band, the error barely moves,
// and the model in memory is exactly what the file stores.
#include <catch2/catch.hpp>

#include <filesystem>

#include "brdf/model_registry.h"
#include "compress/compress.h"
#include "compress/presets.h"
#include "support/test_paths.h"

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
