// `facet run` end to end on tiny scenes: every output is written, the report carries the
// figures, a second run reuses the cached fit, and a scene without measured materials never
// touches compress/ (no cache folder, no fit), and the compressed scene takes the fits handed
// over to it instead of hashing the measured file again; the report reads each fit through the
// typed fit summary.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/spectral_pack.h"
#include "analysis/run/run_report.h"
#include "analysis/run/scene_run.h"
#include "renderer/scene/scene_loader.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::analysis;
using namespace facet::render;
namespace fs = std::filesystem;

namespace {
void write_scene(const std::string& path, const std::string& material_json) {
  std::ofstream(path) << R"({
  "camera": {"position": [0, 0.6, 3], "look_at": [0, 0, 0], "fov": 30},
  "film": {"width": 24, "height": 24, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 4, "max_depth": 3, "seed": 5},
  "materials": {"m": )" + material_json + R"(, "ground": {"type": "diffuse", "reflectance": 0.3}},
  "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.8, "material": "m", "tangent": [1, 0, 0]},
             {"type": "rectangle", "center": [0, -0.8, 0], "u": [4, 0, 0], "v": [0, 0, -4], "material": "ground"}],
  "environment": {"type": "studio"}
})";
}

/// A scene with a small measured gold file (GGX, roughness alpha) in `dir`, and the run's
/// options: out/ beside it, no progress, a high-spp render of 8 spp.
analysis::RunOptions measured_gold_run(const std::string& dir, const std::string& alpha) {
  BrdfPtr model = make_model("ggx_conductor", ModelParams::parse({"alpha=" + alpha, "metal=gold"}, "test"));
  AcquisitionSettings s = acquisition_preset("small", false, true);
  s.progress = false;
  write_rgl_file(dir + "/gold.bsdf", acquire_rgl(*model, s));
  write_scene(dir + "/scene.json", R"({"type": "measured", "file": "gold.bsdf"})");
  analysis::RunOptions opt;
  opt.scene = dir + "/scene.json";
  opt.out_dir = dir + "/out";
  opt.progress = false;
  opt.truth_spp = 8;
  return opt;
}
}  // namespace

TEST_CASE("facet run: measured scene end to end, then from the cache") {
  std::string dir = test::scratch_dir("run_measured");
  analysis::RunOptions opt = measured_gold_run(dir, "0.4");
  nlohmann::json r = analysis::run_scene(opt);
  for (const char* f : {"reference.exr", "reference.png", "compressed.exr", "compressed.png",
                        "reference_high_spp.exr", "heatmap.png", "side_by_side.png",
                        "error_vs_time.png", "compression_error.png", "report.md", "report.json"})
    CHECK(fs::exists(opt.out_dir + "/" + f));
  REQUIRE(r["fits"].size() == 1);
  CHECK_FALSE(r["fits"][0]["reused_from_cache"].get<bool>());
  CHECK(r["fits"][0]["report"]["compression_ratio"].get<double>() > 1.0);
  // The sweep covers 1, 2, 4 spp for both materials.
  CHECK(r["sweep"].size() == 6);
  const auto& all = r["comparison"]["object"];
  CHECK(all["count"].get<int>() > 0);
  // The fit: an isotropic GGX α = 0.4 is the model's own form but for the height-correlated G2
  // (a few % at these angles) and the small RGL file's interpolation: BRDF-space error under
  // 10 % away from grazing and at the peak (measured 2.6 % and 2.8 %). (Beyond 89.4° the fit
  // reaches 3.3x its data's maximum: the file's clamp holds it at 2x; the report says so.)
  const auto& fr = r["fits"][0]["report"];
  CHECK(fr["error"]["rest"]["nrmse_cos"].get<double>() < 0.1);
  CHECK(fr["error"]["peak"]["nrmse_cos"].get<double>() < 0.1);
  CHECK(fr.contains("bound"));
  // The noise self-check — the measured render against the high-spp one, another seed — reads
  // zero within 3 standard errors (the pixel classification comes from a render of its own
  // seed, so no pixel is selected by the compared renders' noise); the compressed render's
  // compression error is reported with its interval, and every sweep render from 2 spp on too.
  const auto& self = r["noise_self_check"]["object"];
  INFO("self-check " << self.dump());
  CHECK(std::abs(self["mean_square"].get<double>()) <= 3 * self["mean_square_se"].get<double>());
  const auto& ce = r["compression_error"]["object"];
  CHECK(ce["interval_95"][0].get<double>() <= ce["compression_error_rms"].get<double>());
  CHECK(ce["noise_rms"].get<double>() > 0);
  for (const auto& row : r["sweep"]) CHECK(row.contains("compression_error") == (row["spp"].get<int>() >= 2));
  std::ifstream md(opt.out_dir + "/report.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("Compression error, apart from Monte-Carlo noise") &&
                       Catch::Contains("zero within 3 standard errors"));

  nlohmann::json again = analysis::run_scene(opt);
  CHECK(again["fits"][0]["reused_from_cache"].get<bool>());
}

TEST_CASE("facet run: a scene without measured materials never touches compress/") {
  std::string dir = test::scratch_dir("run_analytic");
  write_scene(dir + "/scene.json", R"({"type": "diffuse", "reflectance": 0.7})");
  analysis::RunOptions opt;
  opt.scene = dir + "/scene.json";
  opt.out_dir = dir + "/out";
  opt.progress = false;
  nlohmann::json r = analysis::run_scene(opt);
  CHECK(r["fits"].empty());
  CHECK(r.contains("note"));
  CHECK(fs::exists(opt.out_dir + "/reference.exr"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/cache"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/compressed.exr"));
}

TEST_CASE("a compressed scene takes the fits handed over in SceneOptions::fitted as they are") {
  // `facet run` fits first and hands its BRDFs to the compressed scene load, so the measured
  // file is hashed once. The file here is no BRDF at all: reading, hashing or fitting it would
  // fail or write to the cache; taking the handed-over BRDF does neither.
  std::string dir = test::scratch_dir("run_fitted");
  std::ofstream(dir + "/wing.bsdf") << "not a measured file";
  write_scene(dir + "/scene.json", R"({"type": "measured", "file": "wing.bsdf"})");
  BrdfPtr stand_in = make_model("lambertian", ModelParams::parse({"albedo=0.25"}, "test"));
  render::SceneOptions so;
  so.mode = render::MaterialMode::Compressed;
  so.compress.cache_dir = dir + "/cache";
  so.fitted[dir + "/wing.bsdf"] = stand_in;
  render::Scene s = render::load_scene(dir + "/scene.json", so);
  const render::Material* m = nullptr;
  for (const auto& x : s.materials)
    if (x.name == "m") m = &x;
  REQUIRE(m);
  CHECK(m->kind == render::MaterialKind::Compressed);
  CHECK(m->brdf == stand_in);
  CHECK_FALSE(fs::exists(dir + "/cache"));
  // Without the hand-over the same load fits the file, which fails naming it.
  so.fitted.clear();
  CHECK_THROWS_WITH(render::load_scene(dir + "/scene.json", so), Catch::Contains("wing.bsdf"));
}

TEST_CASE("facet run --frontier: one point per preset, measured like the main compression error") {
  std::string dir = test::scratch_dir("run_frontier");
  analysis::RunOptions opt = measured_gold_run(dir, "0.3");
  opt.sweep_max_spp = 1;
  // A wrong name fails before any work: nothing is written.
  opt.frontier = "tiny,huge";
  CHECK_THROWS_WITH(analysis::run_scene(opt), Catch::Contains("unknown preset 'huge'"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/report.md"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/cache"));

  opt.frontier = "tiny,default";
  nlohmann::json r = analysis::run_scene(opt);
  const auto& f = r["frontier"];
  REQUIRE(f.size() == 2);
  CHECK(f[0]["preset"] == "tiny");
  CHECK(f[1]["preset"] == "default");
  // Two fits (on this isotropic file each preset chooses its own lobe count and D basis rank,
  // so their sizes need not follow the ladder's order: measured 3.6 kB against 3.2 kB).
  CHECK(f[0]["summary"] != f[1]["summary"]);
  CHECK(f[0]["output_bytes"].get<double>() > 0);
  // The default point is the run's own compressed material: the same fit (from the cache), the
  // same seed and samples, so the same render bit for bit and the same estimate exactly.
  CHECK(f[1]["fits_reused_from_cache"].get<bool>());
  const auto& main_fit = r["fits"][0]["report"];
  CHECK(f[1]["output_bytes"] == main_fit["output_bytes"]);
  CHECK(f[1]["brdf_nrmse_cos"].get<double>() == main_fit["error"]["overall"]["nrmse_cos"].get<double>());
  CHECK(f[1]["image_compression_error"]["compression_error_rms"].get<double>() ==
        r["compression_error"]["object"]["compression_error_rms"].get<double>());
  for (const auto& p : f) {
    const double ratio = p["input_bytes_like_for_like"].get<double>() / p["output_bytes"].get<double>();
    CHECK(p["ratio_like_for_like"].get<double>() == Approx(ratio).epsilon(1e-12));
    const auto& e = p["image_compression_error"];
    CHECK(e["interval_95"][0].get<double>() <= e["compression_error_rms"].get<double>());
    CHECK(e["compression_error_rms"].get<double>() <= e["interval_95"][1].get<double>());
    CHECK(p["image_windows_5x5"]["pixels"].get<int>() == e["count"].get<int>());
    CHECK(p["image_windows_5x5"]["noise_p95"].get<double>() > 0);  // 4 spp: the noise is visible
    CHECK(p.contains("image_compression_error_near_grazing"));
  }
  for (const char* file : {"frontier.png", "frontier.gp", "frontier_fit_time.png"}) CHECK(fs::exists(opt.out_dir + "/" + file));
  std::ifstream md(opt.out_dir + "/report.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("Size against error: one point per preset") && Catch::Contains("| tiny |") &&
                       Catch::Contains("| default |"));
}

TEST_CASE("facet run --frontier with spectral packs: the file's own tables, scored on the fits' pairs") {
  std::string dir = test::scratch_dir("run_frontier_pack");
  analysis::RunOptions opt = measured_gold_run(dir, "0.3");
  opt.sweep_max_spp = 1;
  opt.frontier = "default,pack2,pack8";
  nlohmann::json r = analysis::run_scene(opt);
  const auto& f = r["frontier"];
  REQUIRE(f.size() == 3);
  CHECK(f[1]["preset"] == "pack2");
  CHECK_THAT(f[2]["summary"].get<std::string>(), Catch::Contains("spectral pack"));
  // Packs are written to the run's cache folder; their size is the file's.
  const std::string pack8 = opt.out_dir + "/cache/pack8.0.gold.bsdf";
  REQUIRE(fs::exists(pack8));
  CHECK(f[2]["output_bytes"].get<uint64_t>() == fs::file_size(pack8));
  CHECK(f[2]["ratio_like_for_like"].get<double>() ==
        Approx(f[2]["input_bytes_like_for_like"].get<double>() / f[2]["output_bytes"].get<double>()).epsilon(1e-12));
  // At full rank (8 of 8 bands) only f16 rounding is left: a node's row is off by at most
  // 2^-12·√8 = 1.4e-3 of its incidence's largest, and an eval is a convex combination of nodes
  // (test_spectral_pack.cpp), so nrmse_cos is under that times the largest value's ratio to
  // the RMS over the pairs: 0.014 allows a ratio of 10 (measured: 1.3e-4). Rank 2 drops
  // spectral detail of gold's Fresnel, and reads more (3.1e-3); default's fit, 0.025.
  const double full = f[2]["brdf_nrmse_cos"].get<double>(), two = f[1]["brdf_nrmse_cos"].get<double>();
  CHECK(full < 0.014);
  CHECK(two > full);
  CHECK(f[0]["brdf_nrmse_cos"].get<double>() > full);
  std::ifstream md(opt.out_dir + "/report.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("| pack8 |"));
  // Packs run in the run's own process, after its fits: no peak RSS of their own is claimed.
  CHECK(f[2]["fit_peak_rss_mb"].is_null());
  CHECK(f[0]["fit_peak_rss_mb"].get<double>() > 0);
  CHECK_THAT(text, Catch::Contains("— (in the run's process)"));

  // An RGB file cannot be packed: a pack named on its own is refused before any work.
  AcquisitionSettings s = acquisition_preset("small", true, true);
  s.progress = false;
  BrdfPtr gold = make_model("ggx_conductor", ModelParams::parse({"alpha=0.3", "metal=gold"}, "test"));
  write_rgl_file(dir + "/rgb.bsdf", acquire_rgl(*gold, s));
  write_scene(dir + "/rgb.json", R"({"type": "measured", "file": "rgb.bsdf"})");
  opt.scene = dir + "/rgb.json";
  opt.out_dir = dir + "/out_rgb";
  opt.frontier = "tiny,pack";
  CHECK_THROWS_WITH(analysis::run_scene(opt), Catch::Contains("rgb.bsdf") && Catch::Contains("an RGB file"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/cache"));
  opt.frontier = "pack99";
  CHECK_THROWS_WITH(analysis::run_scene(opt), Catch::Contains("'pack99' is no pack"));
}

TEST_CASE("facet run --frontier with corrected fits: the fit through the file's parameterisation, scored on the fits' pairs") {
  std::string dir = test::scratch_dir("run_frontier_corrected");
  analysis::RunOptions opt = measured_gold_run(dir, "0.3");
  opt.sweep_max_spp = 1;
  opt.frontier = "tiny,tiny+c4,tiny+c16";
  nlohmann::json r = analysis::run_scene(opt);
  const auto& f = r["frontier"];
  REQUIRE(f.size() == 3);
  CHECK(f[1]["preset"] == "tiny+c4");
  CHECK_THAT(f[1]["summary"].get<std::string>(), Catch::Contains("luminance correction of 4 x 4"));
  // Written to the run's cache; its size is the file's; like for like against the same bands.
  const std::string c16 = opt.out_dir + "/cache/tiny+c16.0.gold.bsdf";
  REQUIRE(fs::exists(c16));
  CHECK(f[2]["output_bytes"].get<uint64_t>() == fs::file_size(c16));
  CHECK(f[2]["input_bytes_like_for_like"] == f[0]["input_bytes_like_for_like"]);
  CHECK(f[1]["output_bytes"].get<uint64_t>() > f[0]["output_bytes"].get<uint64_t>());  // the fit is inside
  // With a correction node at every data node (the small file's 16 x 16) the luminance is the
  // file's at its nodes and the file's interpolant is the corrected fit's: only the fit's colour
  // error is left, under the fit's own (measured: 0.027 and 0.046).
  CHECK(f[2]["brdf_nrmse_cos"].get<double>() < f[0]["brdf_nrmse_cos"].get<double>());
  CHECK(f[1]["fit_peak_rss_mb"].is_null());
  // In memory: the fit holds every band's tables in float where its file holds spectral bases
  // in half precision, so more than its file; a corrected fit decodes to tables over the file's
  // incidences and nodes (its vndf and CDFs included), far more than its fit.
  const uint64_t fit_memory = f[0]["memory_bytes"].get<uint64_t>(), c16_memory = f[2]["memory_bytes"].get<uint64_t>();
  CHECK(fit_memory > f[0]["output_bytes"].get<uint64_t>());
  CHECK(c16_memory > f[2]["output_bytes"].get<uint64_t>());
  CHECK(c16_memory > fit_memory);
  CHECK(r["frontier_measured_memory_bytes"].get<uint64_t>() > 0);
  std::ifstream md(opt.out_dir + "/report.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("| tiny+c16 |"));
  CHECK_THAT(text, Catch::Contains("| in memory |") && Catch::Contains("where the measured file's, for the bands rendered, are"));

  // A spectral pack is no plain RGL file: a corrected fit named on its own is refused before any work.
  pack_rgl_file(dir + "/gold.bsdf", dir + "/gold.pack.bsdf", SpectralPackOptions{});
  write_scene(dir + "/pack.json", R"({"type": "measured", "file": "gold.pack.bsdf"})");
  opt.scene = dir + "/pack.json";
  opt.out_dir = dir + "/out_pack";
  opt.frontier = "tiny,default+c8";
  CHECK_THROWS_WITH(analysis::run_scene(opt), Catch::Contains("gold.pack.bsdf") && Catch::Contains("a spectral pack"));
  CHECK_FALSE(fs::exists(opt.out_dir + "/cache"));
  for (const char* bad : {"tiny+c99", "huge+c4", "tiny+c"}) {
    opt.frontier = bad;
    CHECK_THROWS_WITH(analysis::run_scene(opt), Catch::Contains(std::string("'") + bad + "' is no corrected fit"));
  }
}

TEST_CASE("facet run's report reads each fit through the typed summary: a report lacking keys is named, not read past") {
  nlohmann::json r = {{"scene", "s.json"},
                      {"fits", nlohmann::json::array({{{"measured_file", "gold.bsdf"}, {"report", {{"input", "gold.bsdf"}}}}})}};
  CHECK_THROWS_WITH(analysis::run_report_markdown(r), Catch::Contains("gold.bsdf") && Catch::Contains("no key"));
}
