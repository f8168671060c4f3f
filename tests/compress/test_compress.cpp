// The compression facade (compress/compress.h): fit → save → load gives the same model, the
// report holds what issue 3 asks for, band selection keeps the interpolation neighbours, and
// errors name what is wrong.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "brdf/util/error.h"
#include "compress/compress.h"
#include "support/test_paths.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

TEST_CASE("fit_brdf with basis and f16: saved file loads to the same model, report complete") {
  test::TestGgx g;
  g.ax = 0.1f;
  g.ay = 0.25f;
  g.alpha_exponent = -0.5f;
  std::vector<float> l;
  for (int i = 0; i < 8; ++i) l.push_back(400.f + 40.f * i);
  g.native = l;
  g.prepare_bands();
  GridSpec grid = make_grid(24, 12, 16, 8, 16, true);
  FitOptions o;
  o.grid = &grid;
  o.progress = false;
  o.validation_pairs = 3000;
  o.band_tol = 0;  // every band: the facade's files and reports per band are what is tested
  FitResult r = fit_brdf(g, o);
  CHECK(r.precision == Precision::F16);
  CHECK(r.bases.at(0).d.rank >= 1);
  CHECK(r.bases.at(0).d.rank <= 8);
  CHECK(r.model.wavelengths == l);
  std::string dir = test::scratch_dir("compress_facade");
  std::string path = dir + "/g.fbrdf";
  save_fit(r, path);
  CHECK(std::filesystem::file_size(path) == r.report.output_bytes);
  BrdfPtr loaded = load_fbrdf(path);
  Vec3 wi = normalize(Vec3{0.3f, 0.2f, 0.9f}), wo = normalize(Vec3{-0.2f, -0.1f, 0.95f});
  std::vector<float> a(8), b(8);
  r.brdf->eval_bands(wi, wo, a);
  loaded->eval_bands(wi, wo, b);
  for (int k = 0; k < 8; ++k) CHECK(a[k] == b[k]);  // the in-memory model is what is stored
  // The fit is decent: a GGX lobe is close to (not exactly) a factored model.
  CHECK(r.report.errors.overall.log_rmse < 0.05);
  CHECK(r.report.errors.grazing.count > 0);
  CHECK(r.report.errors.rest.count > 0);
  CHECK(r.report.ratio > 1);
  r.report.write(dir + "/rep");
  auto j = nlohmann::json::parse(std::ifstream(dir + "/rep/fit_report.json"));
  for (const char* key : {"compression_ratio", "output_bytes", "error", "per_band", "seconds", "peak_rss_mb",
                          "masked_nodes", "masked_values", "basis_rank"})
    CHECK(j.contains(key));
  CHECK(j["per_band"].size() == 8);
  CHECK(j["per_band"][0]["E_trace_seconds_E"].size() >= 2);
  CHECK(std::filesystem::file_size(dir + "/rep/fit_bands.csv") > 100);
  CHECK(std::filesystem::file_size(dir + "/rep/fit_trace.csv") > 100);
  CHECK(describe_fbrdf(path).find("D basis rank") != std::string::npos);
}

TEST_CASE("band selection keeps one neighbour each side") {
  std::vector<float> b = {400, 410, 420, 430, 440, 450};
  CHECK(select_bands(b, 415, 435) == std::vector<float>{410, 420, 430, 440});
  CHECK(select_bands(b, 0, 1e30f) == b);
  CHECK(select_bands(b, 412, 418) == std::vector<float>{410, 420});
  CHECK(select_bands(b, 500, 600) == std::vector<float>{450});
  CHECK(select_bands(b, 100, 200) == std::vector<float>{400});
}

TEST_CASE("facade errors name the problem") {
  test::TestGgx g;
  FitOptions o;
  o.preset = "best";
  CHECK_THROWS_WITH(fit_brdf(g, o), Catch::Contains("unknown preset 'best'"));
  CHECK_THROWS_WITH(load_fbrdf("/nonexistent/x.fbrdf"), Catch::Contains("/nonexistent/x.fbrdf"));
  CHECK_FALSE(is_fbrdf("/nonexistent/x.fbrdf"));
}

TEST_CASE("compressed_from_file reports unreadable inputs by name") {
  std::string dir = test::scratch_dir("compress_from_file");
  std::string junk = dir + "/junk.bsdf";
  {
    std::ofstream out(junk, std::ios::binary);
    out << "definitely not a BRDF file";
  }
  CompressOptions o;
  o.cache_dir = dir + "/cache";
  o.progress = false;
  CHECK_THROWS_WITH(compressed_from_file(junk, o), Catch::Contains(junk));
  CHECK_THROWS_WITH(compressed_from_file(dir + "/missing.bsdf", o), Catch::Contains("missing.bsdf"));
}

TEST_CASE("both presets on their full grids: default no worse than paper on a GGX lobe") {
  // One band of an anisotropic GGX on the presets' own grids (paper: 45x10x45x90). The
  // default preset's claim — an error no worse than the paper's — checked on the validation
  // pairs, which both fits share.
  test::TestGgx g;
  g.ax = 0.08f;
  g.ay = 0.3f;
  FitOptions o;
  o.progress = false;
  o.validation_pairs = 8000;
  o.wavelengths = {550.f};
  o.preset = "paper";
  FitResult p = fit_brdf(g, o);
  o.preset = "default";
  FitResult d = fit_brdf(g, o);
  INFO("paper nrmse " << p.report.errors.overall.nrmse << " log-rmse " << p.report.errors.overall.log_rmse
                      << "; default " << d.report.errors.overall.nrmse << " " << d.report.errors.overall.log_rmse);
  CHECK(d.report.errors.overall.log_rmse <= p.report.errors.overall.log_rmse);
  CHECK(d.report.errors.overall.rel_p50 <= p.report.errors.overall.rel_p50);
}

TEST_CASE("presets tiny, default, fine: larger files, lower errors (a size-error frontier)") {
  // The anisotropic GGX of the test above times the Morpho material's ridge shadowing (so the
  // azimuth of G matters), one band, each preset as shipped; the validation pairs are shared.
  test::TestGgx g;
  g.ax = 0.08f;
  g.ay = 0.3f;
  auto ridged = test::EditedBrdf(g, [](const Vec3& wi, const Vec3& wo, float, float v) {
    auto vis = [](const Vec3& w) { return w.z / (w.z + 0.6f * std::abs(w.y)); };
    return (wi.z > 0 && wo.z > 0) ? v * vis(wi) * vis(wo) : 0.f;
  });
  FitOptions o;
  o.progress = false;
  o.validation_pairs = 8000;
  o.wavelengths = {550.f};
  std::vector<double> bytes, err;
  for (const std::string& p : preset_ladder()) {
    o.preset = p;
    FitResult r = fit_brdf(ridged, o);
    bytes.push_back(double(r.report.output_bytes));
    err.push_back(r.report.errors.overall.nrmse);
    INFO(p << ": " << bytes.back() << " bytes, nrmse " << err.back());
    CHECK(r.report.bound.ok());
  }
  INFO("nrmse tiny " << err[0] << ", default " << err[1] << ", fine " << err[2]);
  CHECK(bytes[0] < bytes[1]);
  CHECK(bytes[1] < bytes[2]);
  CHECK(err[1] < err[0]);
  CHECK(err[2] <= err[1] * 1.02);  // a finer grid is no worse (2 %: f16 and the basis's rounding)
}
