// The size–error frontier of `facet run --frontier` (see frontier.h).
#include "analysis/run/frontier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <sstream>

#include "analysis/compare/compare_report.h"
#include "analysis/compare/error_stats.h"
#include "analysis/compare/plot.h"
#include "brdf/measured_file.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "compress/fit_cache.h"
#include "compress/metrics.h"
#include "compress/presets.h"
#include "compress/report.h"

namespace facet::analysis {

using nlohmann::json;

namespace {

/// The source paper's compression ratio (METHOD.md: 108.8 MB of data, 3.2 MB of parameters).
constexpr double kPaperRatio = 34.0;

std::string pct(double v, int digits = 1) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f %%", digits, 100.0 * v);
  return b;
}

std::string interval(const BiasStats& s) {
  char b[64];
  std::snprintf(b, sizeof b, "[%.1f, %.1f]", 100.0 * s.bias_rms_lo(), 100.0 * s.bias_rms_hi());
  return b;
}

json window_json(const WindowStats& w) {
  return {{"pixels", w.count}, {"mean", w.mean}, {"p95", w.p95}, {"noise_mean", w.noise_mean}, {"noise_p95", w.noise_p95}};
}

}  // namespace

WindowStats window_stats(const BiasResult& b, const std::vector<uint8_t>& subset) {
  std::vector<float> e, n;
  for (size_t i = 0; i < b.mask.size(); ++i)
    if (b.mask[i] && (subset.empty() || subset[i])) {
      e.push_back(b.bias_map[i]);
      n.push_back(b.noise_map[i]);
    }
  WindowStats w;
  w.count = e.size();
  if (e.empty()) return w;
  for (size_t i = 0; i < e.size(); ++i) {
    w.mean += e[i];
    w.noise_mean += n[i];
  }
  w.mean /= double(e.size());
  w.noise_mean /= double(e.size());
  std::sort(e.begin(), e.end());
  std::sort(n.begin(), n.end());
  w.p95 = percentile_sorted(e, 0.95);
  w.noise_p95 = percentile_sorted(n, 0.95);
  return w;
}

int pack_rank(const std::string& name) {
  if (name.rfind("pack", 0) != 0) return 0;
  if (name == "pack") return kFrontierPackRank;
  const std::string digits = name.substr(4);
  const bool number = !digits.empty() && digits.size() <= 2 &&
                      std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int k = number ? std::stoi(digits) : 0;
  if (k < 1 || k > kMaxPackRank)
    fail("--frontier: '", name, "' is no pack: give pack (rank ", kFrontierPackRank, ") or packK, K from 1 to ",
         kMaxPackRank);
  return k;
}

CorrectedEntry corrected_entry(const std::string& name) {
  const size_t at = name.find("+c");
  if (at == std::string::npos) return {};
  const std::string preset = name.substr(0, at), digits = name.substr(at + 2);
  const std::vector<std::string> known = compress::preset_names();
  const bool number = !digits.empty() && digits.size() <= 2 &&
                      std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int m = number ? std::stoi(digits) : 0;
  if (std::find(known.begin(), known.end(), preset) == known.end() || m < 2 || m > int(compress::kMaxCorrectionGrid))
    fail("--frontier: '", name, "' is no corrected fit: give PRESET+cM, a preset's name and M from 2 to ",
         compress::kMaxCorrectionGrid, " (e.g. default+c8)");
  return {preset, uint32_t(m)};
}

std::vector<std::string> frontier_presets(const std::string& spec) {
  if (spec == "all") {
    std::vector<std::string> p = compress::preset_ladder();
    p.push_back("paper");
    p.push_back("pack");
    for (const char* c : kFrontierCorrected) p.push_back(c);
    return p;
  }
  std::vector<std::string> out;
  std::stringstream ss(spec);
  std::string name;
  const std::vector<std::string> known = compress::preset_names();
  while (std::getline(ss, name, ',')) {
    if (pack_rank(name) == 0 && corrected_entry(name).grid == 0 &&
        std::find(known.begin(), known.end(), name) == known.end()) {
      std::string k;
      for (const auto& n : known) k += (k.empty() ? "" : ", ") + n;
      fail("--frontier: unknown preset '", name, "' (presets: ", k,
           "; a spectral pack: pack or packK; a corrected fit: PRESET+cM; or all)");
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) fail("--frontier: preset '", name, "' named twice");
    out.push_back(name);
  }
  if (out.empty()) fail("--frontier: no preset named (give all, or a comma-separated list)");
  return out;
}

namespace {

}  // namespace

std::string pack_refusal(const std::string& path) {
  if (detect_measured_format(path) != MeasuredFormat::Rgl) return "not an RGL .bsdf";
  TensorFile f(path);
  if (is_spectral_pack(f)) return "already a spectral pack";
  if (!f.find("spectra")) return "an RGB file";
  return "";
}

std::string entry_refusal(const std::string& entry, const std::vector<std::string>& measured) {
  const bool pack = pack_rank(entry) != 0, corrected = !pack && corrected_entry(entry).grid != 0;
  if (!pack && !corrected) return "";
  for (const std::string& m : measured)
    if (const std::string why = pack ? pack_refusal(m) : compress::correction_refusal(m); !why.empty())
      return str(pack ? "a spectral pack needs spectral RGL files; " : "a corrected fit needs plain RGL files; ", m, ": ", why);
  return "";
}

namespace {

/// The pack entry's point: each measured file packed at `rank` over the bands the run loads,
/// its errors on the validation pairs a fit of it is scored on (compress/metrics.h), the
/// decoded pack in so.fitted for the compressed render.
void pack_materials(const FrontierSetup& setup, int rank, SceneOptions& so, FrontierPoint& p) {
  if (setup.pack_dir.empty()) fail("frontier: no folder to write the spectral packs to");
  LoadOptions lo;
  lo.lambda_min = so.compress.lambda_min;
  lo.lambda_max = so.compress.lambda_max;
  p.summary = str("spectral pack: the file's own tables, its spectra as a rank-", rank,
                  " basis across bands (cie norm, f16 coefficients; brdf/rgl/spectral_pack.h)");
  p.reused = false;
  for (size_t i = 0; i < setup.measured.size(); ++i) {
    const auto& [path, loaded] = setup.measured[i];
    const auto t0 = std::chrono::steady_clock::now();
    const RglTables t = read_rgl_tables(TensorFile(path), lo);
    SpectralPackOptions o;
    o.rank = std::min<int>(rank, int(t.n_bands()));
    const std::string out = str(setup.pack_dir, "/pack", rank, ".", i, ".",
                                std::filesystem::path(path).stem().string(), ".bsdf");
    const SpectralPackStats st = write_spectral_pack(t, out, o);
    BrdfPtr pack = load_rgl(out, lo);
    p.fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.output_bytes += st.bytes;
    p.input_bytes += measured_bytes(path, t.n_bands());
    const compress::ValidationSet vs =
        compress::make_validation_set(*loaded, compress::FitOptions{}.validation_pairs, compress::validation_seed(*loaded));
    const compress::BrdfErrors e = compress::brdf_errors(*loaded, *pack, t.wavelengths, vs);
    p.brdf_nrmse = std::max(p.brdf_nrmse, e.overall.nrmse);
    p.brdf_nrmse_grazing = std::max(p.brdf_nrmse_grazing, e.grazing.nrmse);
    so.fitted[path] = pack;
  }
  // Packing runs inside the run's process, after its fits: the process's peak would be theirs.
  p.peak_rss_mb = -1;
}

/// A preset's point: each measured file fitted (through the fit cache), the fits in so.fitted.
void fit_materials(const FrontierSetup& setup, const std::string& preset, SceneOptions& so, FrontierPoint& p) {
  p.summary = compress::make_preset(preset).summary;
  so.compress.preset = preset;
  p.reused = true;
  for (const auto& [path, loaded] : setup.measured) {
    compress::CachedFit fit = compress::fit_cached(path, so.compress, loaded);
    const compress::FitSummary& r = fit.summary;
    p.output_bytes += r.output_bytes;
    p.input_bytes += r.input_bytes;
    p.fit_seconds += r.total_seconds;
    p.peak_rss_mb = std::max(p.peak_rss_mb, r.peak_rss_mb);
    p.brdf_nrmse = std::max(p.brdf_nrmse, r.overall.nrmse);
    p.brdf_nrmse_grazing = std::max(p.brdf_nrmse_grazing, r.grazing.nrmse);
    p.reused = p.reused && fit.reused;
    so.fitted[path] = fit.brdf;
  }
}

/// A corrected fit's point: each measured file fitted with the entry's preset (through the fit
/// cache), the fit corrected in the file's parameterisation (compress/corrected_fit.h) and
/// written to the run's cache, scored on the fits' validation pairs, decoded in so.fitted.
void correct_materials(const FrontierSetup& setup, const CorrectedEntry& c, SceneOptions& so, FrontierPoint& p) {
  if (setup.pack_dir.empty()) fail("frontier: no folder to write the corrected fits to");
  p.summary = str(compress::make_preset(c.preset).summary, "; seen through the file's parameterisation with a luminance "
                  "correction of ", c.grid, " x ", c.grid, " per incidence (compress/corrected_fit.h)");
  so.compress.preset = c.preset;
  p.reused = true;
  LoadOptions lo;
  lo.lambda_min = so.compress.lambda_min;
  lo.lambda_max = so.compress.lambda_max;
  for (size_t i = 0; i < setup.measured.size(); ++i) {
    const auto& [path, loaded] = setup.measured[i];
    compress::CachedFit fit = compress::fit_cached(path, so.compress, loaded);
    if (fit.cache_path.empty()) fail("frontier: a corrected fit needs the run's fit cache (its fits' files)");
    const auto t0 = std::chrono::steady_clock::now();
    const std::string out = str(setup.pack_dir, "/", c.preset, "+c", c.grid, ".", i, ".",
                                std::filesystem::path(path).stem().string(), ".bsdf");
    compress::CorrectionOptions o;
    o.grid = c.grid;
    o.progress = setup.progress;
    const compress::CorrectedFitStats st = compress::write_corrected_fit(path, fit.cache_path, out, o);
    BrdfPtr corrected = compress::load_corrected_fit(out, lo);
    p.fit_seconds += fit.summary.total_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.output_bytes += st.bytes;
    p.input_bytes += fit.summary.input_bytes;
    p.reused = p.reused && fit.reused;
    const std::vector<float> bands(corrected->bands().begin(), corrected->bands().end());
    const compress::ValidationSet vs =
        compress::make_validation_set(*loaded, compress::FitOptions{}.validation_pairs, compress::validation_seed(*loaded));
    const compress::BrdfErrors e = compress::brdf_errors(*loaded, *corrected, bands, vs);
    p.brdf_nrmse = std::max(p.brdf_nrmse, e.overall.nrmse);
    p.brdf_nrmse_grazing = std::max(p.brdf_nrmse_grazing, e.grazing.nrmse);
    so.fitted[path] = corrected;
  }
  // The correction runs inside the run's process, after its fits: its peak is not its own.
  p.peak_rss_mb = -1;
}

}  // namespace

std::vector<FrontierPoint> run_frontier(const FrontierSetup& setup) {
  if (!setup.truth) fail("frontier: no high-spp reference render");
  std::vector<FrontierPoint> points;
  for (size_t k = 0; k < setup.presets.size(); ++k) {
    const std::string& preset = setup.presets[k];
    if (setup.progress) std::fprintf(stderr, "frontier: preset %s (%zu of %zu)\n", preset.c_str(), k + 1, setup.presets.size());
    FrontierPoint p;
    p.preset = preset;
    SceneOptions so = setup.scene_options;
    so.mode = MaterialMode::Compressed;
    so.fitted.clear();
    std::vector<std::string> paths;
    for (const auto& m : setup.measured) paths.push_back(m.first);
    if (const std::string why = entry_refusal(preset, paths); !why.empty()) {
      if (!setup.skip_unpackable) fail("--frontier ", preset, ": ", why);
      if (setup.progress) std::fprintf(stderr, "frontier: %s left out (%s)\n", preset.c_str(), why.c_str());
      continue;
    }
    if (const int rank = pack_rank(preset))
      pack_materials(setup, rank, so, p);
    else if (const CorrectedEntry c = corrected_entry(preset); c.grid)
      correct_materials(setup, c, so, p);
    else
      fit_materials(setup, preset, so, p);
    p.ratio = p.output_bytes > 0 ? double(p.input_bytes) / double(p.output_bytes) : 0.0;
    for (const auto& [path, material] : so.fitted) p.memory_bytes += material->memory_bytes();
    Scene scene = load_scene(setup.scene, so);
    RenderOptions ro = setup.render;
    ro.label = "compressed (" + preset + ")";
    RenderResult r = render::render(scene, ro);
    p.render_seconds = r.seconds;
    const std::string name = "compressed render (" + preset + ")";
    NoisyLuminance nl = noisy_luminance({name, &r.image, &r.variance, &r.luminance_variance, r.spp});
    p.image = estimate_bias(*setup.truth, nl, setup.object, setup.grazing, setup.floor);
    p.windows = window_stats(p.image, {});
    if (!setup.grazing.empty()) {
      std::vector<uint8_t> rest(setup.grazing.size());
      for (size_t i = 0; i < rest.size(); ++i) rest[i] = !setup.grazing[i];
      p.windows_grazing = window_stats(p.image, setup.grazing);
      p.windows_rest = window_stats(p.image, rest);
    }
    points.push_back(std::move(p));
  }
  return points;
}

json frontier_json(const std::vector<FrontierPoint>& points) {
  json a = json::array();
  for (const FrontierPoint& p : points) {
    json j = {{"preset", p.preset}, {"summary", p.summary}, {"output_bytes", p.output_bytes}, {"memory_bytes", p.memory_bytes},
              {"input_bytes_like_for_like", p.input_bytes}, {"ratio_like_for_like", p.ratio},
              {"fit_seconds", p.fit_seconds}, {"fit_peak_rss_mb", p.peak_rss_mb >= 0 ? json(p.peak_rss_mb) : json(nullptr)}, {"fits_reused_from_cache", p.reused},
              {"brdf_nrmse_cos", p.brdf_nrmse}, {"brdf_nrmse_cos_above_80deg", p.brdf_nrmse_grazing},
              {"render_seconds", p.render_seconds},
              {"image_compression_error", json(p.image.all)},
              {"image_windows_5x5", window_json(p.windows)}};
    if (p.image.near_grazing) {
      j["image_compression_error_near_grazing"] = json(*p.image.near_grazing);
      j["image_compression_error_rest"] = json(*p.image.rest);
      j["image_windows_5x5_near_grazing"] = window_json(p.windows_grazing);
      j["image_windows_5x5_rest"] = window_json(p.windows_rest);
    }
    a.push_back(j);
  }
  return a;
}

std::string frontier_markdown(const std::vector<FrontierPoint>& points) {
  std::ostringstream o;
  o << "| preset | size | in memory | ratio (like for like) | fit | peak RSS of the fitting process | BRDF nrmse_cos (>80°) "
       "| image error, RMS [95 %] | near grazing / rest | 5×5 windows: mean, p95 (noise p95) | render |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n";
  char b[512];
  for (const FrontierPoint& p : points) {
    std::string split = "—";
    if (p.image.near_grazing && p.image.rest)
      split = pct(p.image.near_grazing->bias_rms()) + " / " + pct(p.image.rest->bias_rms());
    char rss[32] = "— (in the run's process)";
    if (p.peak_rss_mb >= 0) std::snprintf(rss, sizeof rss, "%.0f MB", p.peak_rss_mb);
    std::snprintf(b, sizeof b, "| %s | %.1f kB | %.1f MB | %.0f× | %.1f s%s | %s | %.3f (%.3f) | %s %s | %s | %s, %s (%s) | %.2f s |\n",
                  p.preset.c_str(), p.output_bytes / 1000.0, p.memory_bytes / 1e6, p.ratio, p.fit_seconds, p.reused ? " (cached)" : "",
                  rss, p.brdf_nrmse, p.brdf_nrmse_grazing, pct(p.image.all.bias_rms()).c_str(),
                  interval(p.image.all).c_str(), split.c_str(), pct(p.windows.mean).c_str(), pct(p.windows.p95).c_str(),
                  pct(p.windows.noise_p95).c_str(), p.render_seconds);
    o << b;
  }
  return o.str();
}

std::vector<std::string> write_frontier_plots(const std::string& dir, const std::vector<FrontierPoint>& points) {
  std::vector<std::string> written;
  if (points.empty()) return written;
  std::vector<const FrontierPoint*> by_size;
  for (const auto& p : points) by_size.push_back(&p);
  std::sort(by_size.begin(), by_size.end(), [](auto* a, auto* b) { return a->output_bytes < b->output_bytes; });
  LinePlot f;
  f.title = "size against compression error, one point per preset (and per spectral pack, corrected fit)";
  f.x_label = "compressed size [bytes]";
  f.y_label = "relative error";
  f.log_x = f.log_y = true;
  // The ladder (tiny, default, fine, ...) joined; the paper's configuration, not a point of it,
  // as points of its own.
  PlotSeries brdf{"BRDF space: nrmse_cos on the validation pairs", {}, {}};
  PlotSeries image{"image: relative RMS compression error, noise removed", {}, {}};
  PlotSeries image_hi{"image: upper end of its 95 % interval", {}, {}};
  PlotSeries paper_brdf{"paper's configuration, BRDF space", {}, {}, false};
  PlotSeries paper_image{"paper's configuration, image (noise removed)", {}, {}, false};
  // Other representations than the ladder's fits: points of their own.
  struct Others {
    PlotSeries brdf, image, hi;
  };
  Others packs{{"spectral packs (the file's own tables), BRDF space", {}, {}, false},
               {"spectral packs, image (noise removed)", {}, {}, false},
               {"spectral packs: upper end of the 95 % interval", {}, {}, false}};
  Others corrected{{"corrected fits (the file's parameterisation), BRDF space", {}, {}, false},
                   {"corrected fits, image (noise removed)", {}, {}, false},
                   {"corrected fits: upper end of the 95 % interval", {}, {}, false}};
  for (const FrontierPoint* p : by_size) {
    const double x = double(std::max<uint64_t>(p->output_bytes, 1));
    if (Others* o = pack_rank(p->preset) ? &packs : corrected_entry(p->preset).grid ? &corrected : nullptr) {
      if (p->brdf_nrmse > 0) {
        o->brdf.x.push_back(x);
        o->brdf.y.push_back(p->brdf_nrmse);
      }
      if (p->image.all.bias_rms() > 0) {
        o->image.x.push_back(x);
        o->image.y.push_back(p->image.all.bias_rms());
      }
      if (p->image.all.bias_rms_hi() > 0) {
        o->hi.x.push_back(x);
        o->hi.y.push_back(p->image.all.bias_rms_hi());
        f.labels.push_back({p->preset, x, p->image.all.bias_rms_hi()});
      } else if (p->brdf_nrmse > 0) {  // no image error the noise cannot explain: said in words
        f.labels.push_back({p->preset + ": image 0", x, p->brdf_nrmse});
      }
      continue;
    }
    const bool paper = p->preset == "paper";
    if (p->brdf_nrmse > 0) {
      (paper ? paper_brdf : brdf).x.push_back(x);
      (paper ? paper_brdf : brdf).y.push_back(p->brdf_nrmse);
    }
    // An estimate of zero (no error the noise cannot explain) has no place on a log axis: its
    // interval's upper end still shows what the renders can tell.
    if (p->image.all.bias_rms() > 0) {
      (paper ? paper_image : image).x.push_back(x);
      (paper ? paper_image : image).y.push_back(p->image.all.bias_rms());
    }
    if (p->image.all.bias_rms_hi() > 0 && !paper) {
      image_hi.x.push_back(x);
      image_hi.y.push_back(p->image.all.bias_rms_hi());
    }
    const double ly = p->image.all.bias_rms_hi() > 0 ? p->image.all.bias_rms_hi() : p->brdf_nrmse;
    if (ly > 0) f.labels.push_back({p->preset, x, ly});
  }
  for (PlotSeries* s : {&brdf, &image, &image_hi, &paper_brdf, &paper_image, &packs.brdf, &packs.image, &packs.hi,
                        &corrected.brdf, &corrected.image, &corrected.hi})
    if (!s->x.empty()) f.series.push_back(*s);
  f.key = "below";  // several series of points spread over the whole plot: the key under it
  f.height = 760;
  if (by_size.front()->input_bytes > 0)
    f.marks_x.push_back({"the paper's ratio, 34x (size of this input / 34)", double(by_size.front()->input_bytes) / kPaperRatio});
  if (!f.series.empty()) {
    write_line_plot(dir + "/frontier.png", f);
    written.push_back("frontier.png");
  }

  std::vector<const FrontierPoint*> by_time = by_size;
  std::sort(by_time.begin(), by_time.end(), [](auto* a, auto* b) { return a->fit_seconds < b->fit_seconds; });
  LinePlot t;
  t.title = "fit: BRDF-space error against fit time, one point per preset";
  t.x_label = "fit time [s] (resampling, fit, basis, metrics)";
  t.y_label = "nrmse_cos on the validation pairs";
  t.log_x = t.log_y = true;
  PlotSeries s{"presets", {}, {}, false};  // configurations, not a curve
  for (const FrontierPoint* p : by_time) {
    if (!(p->fit_seconds > 0 && p->brdf_nrmse > 0)) continue;
    s.x.push_back(p->fit_seconds);
    s.y.push_back(p->brdf_nrmse);
    t.labels.push_back({p->preset, s.x.back(), s.y.back()});
  }
  if (!s.x.empty()) {
    t.series = {s};
    write_line_plot(dir + "/frontier_fit_time.png", t);
    written.push_back("frontier_fit_time.png");
  }
  return written;
}

}  // namespace facet::analysis
