// The content-hash fit cache behind `facet run` and `compressed` scene materials: a second
// request with the same file, preset and band range loads the cached .fbrdf instead of
// fitting; a changed file or preset misses; a corrupt entry, or one whose report (the sidecar)
// is missing or corrupt, is refitted and replaced; the fit's summary is the same either way.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/util/error.h"
#include "compress/fit_cache.h"
#include "support/test_paths.h"

using namespace facet;
namespace fs = std::filesystem;

namespace {
std::string measure_small(const std::string& path, float albedo) {
  BrdfPtr model = make_model("lambertian", ModelParams::parse({str("albedo=", albedo)}, "test"));
  AcquisitionSettings s = acquisition_preset("small", false, true);
  s.progress = false;
  write_rgl_file(path, acquire_rgl(*model, s));
  return path;
}
}  // namespace

TEST_CASE("fit cache: hit on unchanged input, miss on changed content or preset, refit on corruption") {
  std::string dir = test::scratch_dir("fit_cache");
  std::string file = measure_small(dir + "/a.bsdf", 0.5f);
  compress::CompressOptions o;
  o.cache_dir = dir + "/cache";
  o.progress = false;
  o.lambda_min = 450;
  o.lambda_max = 650;

  compress::CachedFit first = compress::fit_cached(file, o);
  REQUIRE_FALSE(first.reused);
  CHECK_THAT(first.refit_reason, Catch::Contains("no cached fit") && Catch::Contains("yet"));
  REQUIRE(fs::exists(first.cache_path));
  REQUIRE(fs::exists(first.cache_path + ".json"));
  CHECK(first.report.contains("per_band"));

  compress::CachedFit second = compress::fit_cached(file, o);
  CHECK(second.reused);
  CHECK(second.cache_path == first.cache_path);
  // Same model either way: the cached file is what the first fit wrote.
  Vec3 wi = normalize(Vec3{0.3f, 0.1f, 0.9f}), wo = normalize(Vec3{-0.2f, 0.4f, 0.8f});
  CHECK(eval_at(*second.brdf, wi, wo, 550.f) == Approx(eval_at(*first.brdf, wi, wo, 550.f)).epsilon(1e-6));

  // The band range is part of the key.
  compress::CompressOptions narrow = o;
  narrow.lambda_max = 600;
  CHECK(compress::fit_cache_path(file, narrow) != first.cache_path);

  // New content under the same name: another key, a new fit.
  measure_small(file, 0.25f);
  compress::CachedFit changed = compress::fit_cached(file, o);
  CHECK_FALSE(changed.reused);
  CHECK(changed.cache_path != first.cache_path);
  CHECK_THAT(changed.refit_reason, Catch::Contains("an older fit is in"));
  // Acquisition and fit are both scale-equivariant (the NDF is normalised, wC uses ρ/median),
  // so halving the albedo halves the compressed value: up to f16 rounding of the ~5 table
  // entries in the product (2^-11 each, ≲ 3e-3 together).
  CHECK(eval_at(*changed.brdf, wi, wo, 550.f) ==
        Approx(0.5 * eval_at(*first.brdf, wi, wo, 550.f)).epsilon(3e-3));

  // A corrupt cache entry is not trusted: it is refitted and replaced.
  { std::ofstream(changed.cache_path, std::ios::binary | std::ios::trunc) << "FBRDF\0\0\0garbage"; }
  compress::CachedFit repaired = compress::fit_cached(file, o);
  CHECK_FALSE(repaired.reused);
  CHECK_THAT(repaired.refit_reason, Catch::Contains("cannot be read") && Catch::Contains(changed.cache_path));
  CHECK(compress::fit_cached(file, o).reused);
}

TEST_CASE("fit cache key covers the preset's contents and the fitter version") {
  compress::Preset a = compress::make_preset("default"), b = a;
  b.fitter.max_sweeps += 1;
  CHECK(compress::preset_fingerprint(a) != compress::preset_fingerprint(b));
  b = a;
  b.fitter.weights.p = 1.0;
  CHECK(compress::preset_fingerprint(a) != compress::preset_fingerprint(b));
  b = a;
  b.grid.theta_h.n += 1;
  CHECK(compress::preset_fingerprint(a) != compress::preset_fingerprint(b));
  CHECK_THAT(compress::preset_fingerprint(a), Catch::Contains(str("fitter v", compress::kFitterVersion)));
  CHECK(compress::preset_fingerprint(a) != compress::preset_fingerprint(compress::make_preset("paper")));
}

TEST_CASE("fit cache: a missing or corrupt sidecar means a refit with its reason, never another report") {
  std::string dir = test::scratch_dir("fit_cache_sidecar");
  std::string file = measure_small(dir + "/a.bsdf", 0.5f);
  compress::CompressOptions o;
  o.cache_dir = dir + "/cache";
  o.progress = false;
  o.lambda_min = 450;
  o.lambda_max = 650;

  compress::CachedFit fresh = compress::fit_cached(file, o);
  REQUIRE_FALSE(fresh.reused);
  const nlohmann::json summary = fresh.summary.to_json();
  // The summary of a fit run now is the one its stored report reads back as.
  CHECK(compress::FitSummary::from_json(fresh.report, "fresh").to_json() == summary);
  CHECK(fresh.summary.output_bytes > 0);
  CHECK(fresh.summary.overall.count > 0);
  compress::CachedFit reused = compress::fit_cached(file, o);
  REQUIRE(reused.reused);
  CHECK(reused.summary.to_json() == summary);

  const std::string sidecar = fresh.cache_path + ".json";
  struct Damage {
    const char* what;
    const char* expect;  ///< in the refit's reason
  };
  for (Damage d : {Damage{"missing", "missing"}, Damage{"truncated", "not JSON"},
                   Damage{"without its errors", "'error.overall.rmse_cos'"},
                   Damage{"a wrong type", "expected a whole number, found string"}}) {
    {
      INFO("the sidecar " << d.what);
      nlohmann::json j = fresh.report;
      const std::string text = j.dump();
      if (d.what == std::string("missing")) fs::remove(sidecar);
      if (d.what == std::string("truncated")) std::ofstream(sidecar, std::ios::trunc) << text.substr(0, text.size() / 2);
      if (d.what == std::string("without its errors")) {
        j.erase("error");
        std::ofstream(sidecar, std::ios::trunc) << j.dump();
      }
      if (d.what == std::string("a wrong type")) {
        j["output_bytes"] = "many";
        std::ofstream(sidecar, std::ios::trunc) << j.dump();
      }
      compress::CachedFit f = compress::fit_cached(file, o);
      CHECK_FALSE(f.reused);
      CHECK_THAT(f.refit_reason, Catch::Contains(sidecar) && Catch::Contains(d.expect));
      // The refit's report has the fresh fit's shape and figures (the fit is deterministic; the
      // file's size varies by a few bytes with the fit time printed in its stored summary).
      CHECK(f.report.contains("per_band"));
      CHECK(f.summary.grid == fresh.summary.grid);
      CHECK(f.summary.bands == fresh.summary.bands);
      CHECK(f.summary.output_bytes == Approx(fresh.summary.output_bytes).margin(32));
      CHECK(f.summary.overall.nrmse == Approx(fresh.summary.overall.nrmse).epsilon(1e-9));
      // ... and replaced the sidecar: the next request reuses it, with the same summary.
      compress::CachedFit again = compress::fit_cached(file, o);
      CHECK(again.reused);
      CHECK(again.summary.to_json() == f.summary.to_json());
    }
  }
}

TEST_CASE("fit summary: a stored report lacking a key fails naming the file, the key, expected and found") {
  compress::FitReport rep;
  rep.input = "in.bsdf";
  nlohmann::json j = rep.to_json(false);
  CHECK(compress::FitSummary::from_json(j, "x.json").to_json() == rep.summary().to_json());
  nlohmann::json no_grid = j;
  no_grid.erase("grid");
  CHECK_THROWS_WITH(compress::FitSummary::from_json(no_grid, "x.json"),
                    Catch::Contains("x.json") && Catch::Contains("no key 'grid'") && Catch::Contains("a string"));
  nlohmann::json bad = j;
  bad["seconds"] = 3;
  CHECK_THROWS_WITH(compress::FitSummary::from_json(bad, "x.json"),
                    Catch::Contains("'seconds.total'") && Catch::Contains("found number"));
  CHECK_THROWS_WITH(compress::FitSummary::from_json(nlohmann::json::array(), "x.json"),
                    Catch::Contains("x.json") && Catch::Contains("found array"));
}
