// The main job, `facet run` (see scene_run.h). Order of work:
//  1. load the scene with its measured materials (only the bands the film's sensor range needs);
//  2. fit each measured material or reuse its cached fit (compress::fit_cached);
//  3. load the scene again with every measured material swapped for its fit (the BRDFs of
//     step 2, handed over in SceneOptions::fitted: no second hash of the file, no reload);
//  4. render reference and compressed at the same spp and seed; compare them (noise included);
//  5. render the measured material at high spp with another seed, and estimate the compression
//     error apart from the noise (bias_estimate.h) — and, as a self-check, the measured
//     render's against it, which must read zero;
//  6. sweep spp = 1, 2, 4, … for both with a different seed, timing each render and measuring
//     its error against the high-spp render;
//  7. with --frontier, every preset named: fit (cached), render, the compression error
//     (frontier.h);
//  8. plots (gnuplot) and report.md / report.json.
// All or nothing: every output is written into a staging folder beside the output folder
// (.NAME.tmpPID-N), which then takes the output folder's place in one rename (RENAME_EXCHANGE),
// so a run killed at any point leaves the previous complete set of outputs or the new one
// (brdf/util/atomic_file.h: StagedFolder; a killed run's stage is removed by the next run).
#include "analysis/run/scene_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "compress/fit_cache.h"
#include "analysis/compare/bias_estimate.h"
#include "analysis/compare/compare_report.h"
#include "analysis/compare/gnuplot.h"
#include "analysis/compare/heatmap.h"
#include "analysis/compare/image_compare.h"
#include "analysis/compare/plot.h"
#include "renderer/image/output_files.h"
#include "renderer/render.h"
#include "analysis/run/frontier.h"
#include "analysis/run/run_report.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<uint8_t> object_mask(const RenderResult& r) {
  std::vector<uint8_t> m(r.mask.pixel_count());
  for (size_t i = 0; i < m.size(); ++i) m[i] = r.mask.pixels[i * r.mask.channels] >= 0.5f;
  return m;
}

json render_json(const RenderResult& r) {
  return {{"spp", r.spp}, {"seconds", r.seconds}, {"rays_per_second", r.rays_per_second},
          {"samples_per_second", r.samples_per_second}, {"nan_samples", r.nan_samples},
          {"threads", r.threads}};
}

}  // namespace

json run_scene(const RunOptions& opt) {
  auto t_start = std::chrono::steady_clock::now();
  const std::string shown = opt.out_dir;  // where the outputs end up (named in the reports)
  check_output_path((fs::path(shown) / "report.md").string(), "-o", true);
  StagedFolder staged(shown, StagedFolder::Others::Keep, "-o");
  const std::string out = staged.path();  // where they are written
  // A wrong preset name fails before any work.
  const std::vector<std::string> frontier = opt.frontier.empty() ? std::vector<std::string>{} : frontier_presets(opt.frontier);
  // A pack or corrected fit named on its own needs spectral (plain) RGL files: told before any
  // work too (with `all`, a material that cannot be packed or corrected leaves the entry out).
  if (opt.frontier != "all") {
    const std::vector<std::string> measured = list_measured_materials(opt.scene);
    for (const std::string& f : frontier)
      if (const std::string why = entry_refusal(f, measured); !why.empty()) fail("--frontier ", f, ": ", why);
  }
  const std::string cache = opt.cache_dir.empty() ? (fs::path(shown) / "cache").string() : opt.cache_dir;

  SceneOptions so;
  so.mode = MaterialMode::Reference;
  so.check_output = false;  // the run writes into `out`, checked above, not to film.output
  so.threads = opt.threads > 0 ? thread_count(opt.threads) : 0;
  if (opt.spp > 0) so.spp = opt.spp;
  if (opt.width > 0) so.width = opt.width;
  if (opt.height > 0) so.height = opt.height;
  so.compress.preset = opt.preset;
  so.compress.cache_dir = cache;
  so.compress.threads = *so.threads;
  so.compress.progress = opt.progress;
  Scene reference = load_scene(opt.scene, so);
  const int spp = reference.integrator.spp;
  const uint64_t seed = reference.integrator.seed;

  json report;
  report["scene"] = fs::absolute(opt.scene).string();
  report["output_dir"] = fs::absolute(shown).string();
  report["film"] = {{"width", reference.film.width}, {"height", reference.film.height},
                    {"lambda_min", reference.film.lambda_min}, {"lambda_max", reference.film.lambda_max}};
  report["spp"] = spp;
  report["preset"] = opt.preset;

  // 2. Fit (or reuse) every measured material, from the BRDF the reference scene loaded.
  std::vector<std::string> measured = reference.measured_files();
  json fits = json::array();
  std::vector<std::pair<std::string, BrdfPtr>> loaded_measured;
  for (const std::string& path : measured) {
    BrdfPtr loaded;
    for (const Material& m : reference.materials)
      if (m.kind == MaterialKind::Measured && m.file == path) loaded = m.brdf;
    compress::CompressOptions co = so.compress;
    co.lambda_min = reference.film.lambda_min;
    co.lambda_max = reference.film.lambda_max;
    loaded_measured.emplace_back(path, loaded);
    compress::CachedFit fit = compress::fit_cached(path, co, loaded);
    std::string fit_dir = (fs::path(out) / "fit" / fs::path(path).stem()).string();
    fs::create_directories(fit_dir);
    write_text_file_atomic(fit_dir + "/fit_report.json", fit.report.dump(2) + "\n");
    json f = {{"measured_file", path}, {"fbrdf", fit.cache_path}, {"reused_from_cache", fit.reused},
              {"refit_reason", fit.refit_reason},
              {"report", fit.report}};
    fits.push_back(f);
    so.fitted[path] = fit.brdf;  // step 3 takes it as it is: the file is hashed once
  }
  report["fits"] = fits;

  RenderOptions ro;
  ro.threads = *so.threads;
  ro.spp = spp;
  ro.progress = opt.progress;
  ro.label = "reference";
  // The object mask of the comparison: pixels whose camera ray hits a measured material.
  for (size_t i = 0; i < reference.materials.size(); ++i)
    if (reference.materials[i].kind == MaterialKind::Measured) ro.mask_materials.push_back(int(i));
  RenderResult rr = render::render(reference, ro);
  write_render_outputs(rr, reference, out + "/reference");
  report["reference_render"] = render_json(rr);
  if (measured.empty()) {
    // Nothing to compress: compress/ is never touched.
    report["note"] = "the scene uses no measured material: nothing to compress or compare";
    write_run_report(out, report);
    staged.commit();
    return report;
  }

  // 3-4. The compressed scene and its render, same spp and seed.
  so.mode = MaterialMode::Compressed;
  Scene compressed = load_scene(opt.scene, so);
  ro.label = "compressed";
  RenderResult rc = render::render(compressed, ro);
  write_render_outputs(rc, compressed, out + "/compressed");
  report["compressed_render"] = render_json(rc);

  // Which pixels show the material, and which of them are near grazing, from a render of its
  // own seed: a mask taken from any render compared below would select pixels by that render's
  // own noise (an edge pixel enters when its samples happened to hit the object), a bias the
  // noise-removed estimate would then report as compression error. Coverage and cosines do
  // not depend on the BRDF, so the (faster) compressed scene gives them.
  RenderOptions po = ro;
  po.spp = std::clamp(spp / 4, 4, 16);
  po.seed = int64_t(seed + 31337ull);
  po.label = "pixel classification";
  for (size_t i = 0; i < ro.mask_materials.size(); ++i)
    if (compressed.materials.size() != reference.materials.size() ||
        compressed.materials[ro.mask_materials[i]].name != reference.materials[ro.mask_materials[i]].name)
      fail(opt.scene, ": the compressed scene's materials differ from the reference's");
  RenderResult classes = render::render(compressed, po);
  PixelMasks masks;
  masks.object = object_mask(classes);
  masks.object_name = str("pixels showing a measured material (at least half of ", po.spp,
                          " samples of a render with its own seed)");
  masks.grazing = grazing_from_cosines(classes.cos_view, classes.cos_light, "pixel classification render cosines");
  CompareOptions copt;
  copt.reference_name = shown + "/reference.exr";
  copt.compressed_name = shown + "/compressed.exr";
  CompareResult cmp = compare_images(rr.image, rc.image, copt, masks);
  HeatmapScale scale = auto_scale(cmp.all.p99, false);
  FigureText text;
  text.title = "measured (reference) vs compressed, " + std::to_string(spp) + " spp, noise included";
  text.reference_title = "measured";
  text.compressed_title = "compressed (" + opt.preset + ")";
  write_heatmap_png(out + "/heatmap.png", cmp, scale, text);
  report["comparison"] = cmp;
  report["comparison_markdown"] = markdown_table(cmp);
  report["comparison_method"] = describe_method(cmp);
  report["heatmap_scale"] = {{"lo", scale.lo}, {"hi", scale.hi}, {"log", scale.log}, {"rule", scale.rule}};

  // 5. The compression error apart from noise (bias_estimate.h): the compressed render against
  // a high-spp measured render with another seed (independent samples; the reference above
  // shares the compressed render's seed, so their noise is correlated). The same estimate for
  // the measured render against it is the noise self-check: it must read zero within its interval.
  int truth_spp = opt.truth_spp > 0 ? opt.truth_spp : 4 * spp;
  if (truth_spp < 2) fail("--truth-spp ", truth_spp, ": the high-spp render needs at least 2 samples per pixel (a sample variance)");
  RenderOptions to = ro;
  to.spp = truth_spp;
  to.seed = int64_t(seed + 7777777ull);
  to.label = "high-spp measured";
  RenderResult truth = render::render(reference, to);
  write_render_outputs(truth, reference, out + "/reference_high_spp");
  report["high_spp_reference_render"] = render_json(truth);
  auto noisy = [](const RenderResult& r, const std::string& name) {
    return noisy_luminance({name, &r.image, &r.variance, &r.luminance_variance, r.spp});
  };
  const NoisyLuminance nl_truth = noisy(truth, shown + "/reference_high_spp.exr");
  BiasResult bias = estimate_bias(nl_truth, noisy(rc, shown + "/compressed.exr"), masks.object, masks.grazing, cmp.floor);
  BiasResult self_check = estimate_bias(nl_truth, noisy(rr, shown + "/reference.exr"), masks.object, masks.grazing, cmp.floor);
  report["compression_error"] = bias;
  report["compression_error_markdown"] = bias_markdown_table(bias);
  report["noise_self_check"] = self_check;
  report["noise_self_check_markdown"] = bias_markdown_table(self_check);
  {
    HeatmapScale bscale = auto_scale(bias_maps_p99(bias), false);
    write_bias_maps_png(out + "/compression_error.png", bias, bscale,
                        "compression error apart from noise: compressed (" + opt.preset + ", " + std::to_string(spp) +
                            " spp) against measured (" + std::to_string(truth_spp) + " spp, another seed)");
    // The side-by-side figure's third panel is the compression error, not the noise.
    CompareResult shown_cmp = cmp;
    shown_cmp.relative_error = bias.bias_map;
    FigureText st = text;
    st.title = "measured | compressed (" + std::to_string(spp) + " spp) | compression error, noise removed";
    st.heatmap_title = "compression error (noise removed)";
    st.caption = bias_caption(bias, bscale);
    write_side_by_side_png(out + "/side_by_side.png", rr.image, rc.image, shown_cmp, bscale, reference.film.exposure, st);
    report["compression_error_scale"] = {{"lo", bscale.lo}, {"hi", bscale.hi}, {"log", bscale.log}, {"rule", bscale.rule}};
  }
  {
    CompareOptions tco = copt;
    tco.reference_name = shown + "/reference_high_spp.exr";
    tco.floor_absolute = cmp.floor;
    PixelMasks tm = masks;
    CompareResult c = compare_images(truth.image, rc.image, tco, tm);
    report["comparison_against_high_spp"] = c;
    report["comparison_against_high_spp_markdown"] = markdown_table(c);
  }

  // 6. Error against run time: both materials at 1, 2, 4, … spp with another seed, each
  // against the high-spp measured render: the observed relative RMS (noise included) and, from
  // 2 spp on, the noise-removed estimate (which should not depend on spp).
  int sweep_max = opt.sweep_max_spp > 0 ? opt.sweep_max_spp : spp;
  CompareOptions sweep_opt = copt;
  sweep_opt.floor_absolute = cmp.floor;
  PixelMasks sweep_masks;
  sweep_masks.object = masks.object;
  json sweep = json::array();
  PlotSeries s_ref{"measured", {}, {}}, s_cmp{"compressed", {}, {}};
  for (int s = 1; s <= sweep_max; s *= 2) {
    for (int which = 0; which < 2; ++which) {
      const Scene& scene = which == 0 ? reference : compressed;
      RenderOptions so2 = ro;
      so2.seed = int64_t(seed + 1000003ull * uint64_t(s));  // independent of the reference's samples
      so2.spp = s;
      so2.progress = false;
      RenderResult r = render::render(scene, so2);
      const std::string name = str(which == 0 ? "measured" : "compressed", " sweep render at ", s, " spp");
      CompareOptions co = sweep_opt;
      co.compressed_name = name;
      CompareResult c = compare_images(truth.image, r.image, co, sweep_masks);
      BiasResult b = estimate_bias(nl_truth, noisy(r, name), masks.object, {}, cmp.floor);
      (which == 0 ? s_ref : s_cmp).x.push_back(r.seconds);
      (which == 0 ? s_ref : s_cmp).y.push_back(std::max(b.all.observed_rms(), 1e-6));
      json row = {{"material", which == 0 ? "measured" : "compressed"}, {"spp", s},
                  {"seconds", r.seconds}, {"mean_relative_error", c.all.mean},
                  {"median_relative_error", c.all.median}, {"rmse", c.all.rmse},
                  {"observed_relative_rms", b.all.observed_rms()}};
      if (s >= 2)  // a sample variance needs two samples
        row["compression_error"] = {{"rms", b.all.bias_rms()}, {"interval_95", {b.all.bias_rms_lo(), b.all.bias_rms_hi()}}};
      sweep.push_back(row);
    }
  }
  report["sweep"] = sweep;
  std::vector<PlotLevel> levels;
  if (bias.all.bias_rms() > 0) levels.push_back({"compression error (noise removed)", bias.all.bias_rms()});
  if (bias.all.noise_ms_reference > 0)
    levels.push_back({"noise of the " + std::to_string(truth_spp) + "-spp measured render (floor)",
                      std::sqrt(bias.all.noise_ms_reference)});
  write_error_vs_time_plot(out + "/error_vs_time.png", {s_ref, s_cmp},
                           "relative RMS error against render time (vs a " + std::to_string(truth_spp) +
                               "-spp measured render)",
                           "relative RMS error (noise included)", levels);

  // The fit's error against fit time: E / E_data per sweep for a few bands.
  LinePlot fp;
  fp.title = "fit: relative weighted error E / sum(w rho*^2) per sweep";
  fp.x_label = "seconds since the band's fit started";
  fp.y_label = "E / E_data";
  fp.log_y = true;
  for (const json& f : fits) {
    const json& bands = f["report"]["per_band"];
    size_t nb = bands.size();
    for (size_t k = 0; k < 4 && nb > 0; ++k) {
      size_t b = nb == 1 ? 0 : k * (nb - 1) / 3;
      if (k > 0 && nb < 4 && b == (k - 1) * (nb - 1) / 3) continue;
      const json& band = bands[b];
      double E = band.value("E", 0.0), Erel = band.value("E_rel", 0.0);
      if (!(E > 0 && Erel > 0) || !band.contains("E_trace_seconds_E")) continue;
      double E_data = E / Erel;
      PlotSeries ps;
      ps.name = str(fs::path(f["measured_file"].get<std::string>()).stem().string(), " ",
                    band["wavelength"].get<double>(), " nm");
      for (const json& p : band["E_trace_seconds_E"]) {
        ps.x.push_back(std::max(p[0].get<double>(), 1e-4));
        ps.y.push_back(std::max(p[1].get<double>() / E_data, 1e-12));
      }
      if (!ps.x.empty()) fp.series.push_back(ps);
    }
  }
  if (!fp.series.empty()) {
    write_line_plot(out + "/fit_error_vs_time.png", fp);
    report["fit_plot"] = "fit_error_vs_time.png";
  }

  // 7. The size–error frontier: every preset named, measured like the compression error above.
  if (!frontier.empty()) {
    FrontierSetup fs_setup;
    fs_setup.scene = opt.scene;
    fs_setup.scene_options = so;
    fs_setup.scene_options.compress.lambda_min = reference.film.lambda_min;
    fs_setup.scene_options.compress.lambda_max = reference.film.lambda_max;
    fs_setup.measured = loaded_measured;
    fs_setup.render = ro;
    fs_setup.render.progress = false;
    fs_setup.truth = &nl_truth;
    fs_setup.object = masks.object;
    fs_setup.grazing = masks.grazing;
    fs_setup.floor = cmp.floor;
    fs_setup.presets = frontier;
    fs_setup.pack_dir = so.compress.cache_dir.empty() ? out : so.compress.cache_dir;
    fs_setup.skip_unpackable = opt.frontier == "all";
    fs_setup.progress = opt.progress;
    std::vector<FrontierPoint> points = run_frontier(fs_setup);
    report["frontier"] = frontier_json(points);
    uint64_t measured_memory = 0;
    for (const auto& m : loaded_measured) measured_memory += m.second->memory_bytes();
    report["frontier_measured_memory_bytes"] = measured_memory;
    report["frontier_markdown"] = frontier_markdown(points);
    report["frontier_plots"] = write_frontier_plots(out, points);
  }

  report["total_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  write_run_report(out, report);
  staged.commit();
  return report;
}

}  // namespace facet::analysis
