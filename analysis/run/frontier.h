// The size–error frontier of `facet run --frontier` (issue 10 §3): every measured material of
// the scene fitted with each preset (through the fit cache), the scene rendered with each
// preset's fits, and per preset the file size, the like-for-like ratio, the fit's time and
// peak memory, its BRDF-space error on the validation pairs (compress/metrics.h) and the
// image's compression error apart from Monte-Carlo noise against the run's high-spp measured
// render (bias_estimate.h), over the object and split near grazing / rest. Written as a
// table (report.md), JSON, and two log-log plots: size against error (BRDF space and image,
// with the source paper's 34× ratio marked) and BRDF-space error against fit time.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/compare/bias_estimate.h"
#include "renderer/render.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: scenes and renders

/// What the frontier needs from the run that calls it.
struct FrontierSetup {
  std::string scene;                   ///< the scene file
  SceneOptions scene_options;          ///< the run's (threads, spp, size, cache); mode and fits are set per preset
  std::vector<std::pair<std::string, BrdfPtr>> measured;  ///< measured file, as loaded by the reference scene
  RenderOptions render;                ///< spp, seed and object mask of the run's compressed render
  const NoisyLuminance* truth = nullptr;  ///< the high-spp measured render
  std::vector<uint8_t> object, grazing;   ///< pixel classes (a render of their own seed)
  double floor = 0;                    ///< the run's luminance floor
  std::vector<std::string> presets;    ///< in the order to run them (packs: pack_rank; corrected fits: corrected_entry)
  std::string pack_dir;                ///< where packs and corrected fits are written (the run's cache folder)
  /// A pack or corrected-fit entry of a scene with a material that cannot be packed or
  /// corrected (MERL; RGB for packs) is left out with a note (--frontier all) rather than
  /// refused (an entry named on its own).
  bool skip_unpackable = false;
  bool progress = true;
};

/// Statistics of a bias map (bias_estimate.h: the RMS over (2k+1)² windows) over a set of
/// pixels: its mean (which lies between the mean relative error and the RMS where the error
/// is above the noise floor) and 95th percentile, with the noise map's beside them.
struct WindowStats {
  size_t count = 0;
  double mean = 0, p95 = 0, noise_mean = 0, noise_p95 = 0;
};
WindowStats window_stats(const BiasResult& b, const std::vector<uint8_t>& subset);

struct FrontierPoint {
  std::string preset, summary;
  uint64_t output_bytes = 0, input_bytes = 0;  ///< sums over the scene's measured materials
  uint64_t memory_bytes = 0;                   ///< what they hold in memory to render (Brdf::memory_bytes), summed
  double ratio = 0;                            ///< like for like: input_bytes / output_bytes
  double fit_seconds = 0, peak_rss_mb = 0;     ///< from the fit reports (as fitted, cached or not);
                                               ///< a pack's or corrected fit's: −1, not measured apart (JSON null)
  bool reused = false;                         ///< every fit came from the cache
  double brdf_nrmse = 0;                       ///< validation nrmse_cos (the largest over materials)
  double brdf_nrmse_grazing = 0;               ///< ... of pairs beyond 80°
  double render_seconds = 0;
  BiasResult image;                            ///< against the high-spp measured render
  WindowStats windows, windows_grazing, windows_rest;
};

/// Fit, render and measure every preset of `setup.presets`. Throws facet::Error.
std::vector<FrontierPoint> run_frontier(const FrontierSetup& setup);

nlohmann::json frontier_json(const std::vector<FrontierPoint>& points);
std::string frontier_markdown(const std::vector<FrontierPoint>& points);

/// frontier.png (size against BRDF-space and image error, log-log, the paper's 34× ratio as a
/// vertical line) and frontier_fit_time.png (BRDF-space error against fit time) in `dir`;
/// returns the names of those written (a plot with no positive value to show is left out).
std::vector<std::string> write_frontier_plots(const std::string& dir, const std::vector<FrontierPoint>& points);

/// The presets `--frontier` names: "all" is the ladder (compress::preset_ladder()), `paper`,
/// `pack` and kFrontierCorrected; else a comma-separated list of preset names, packs and
/// corrected fits, each checked.
std::vector<std::string> frontier_presets(const std::string& spec);

/// A frontier entry that is a spectral pack of each measured file (brdf/rgl/spectral_pack.h)
/// rather than a fit: "pack" (rank kFrontierPackRank) or "packK" (rank K, 1 .. 64) gives its
/// rank; a preset name gives 0. Other names starting with "pack" throw, naming them.
int pack_rank(const std::string& name);
inline constexpr int kFrontierPackRank = 6;
/// Why a measured file cannot be packed ("" if it can): packs are of spectral RGL files.
std::string pack_refusal(const std::string& path);

/// A frontier entry that is a corrected fit (compress/corrected_fit.h): "PRESET+cM" is the
/// preset's fit of each measured file, seen through the file's parameterisation with a
/// luminance correction of M × M per incidence. Any other name gives {"", 0}; a PRESET+c name
/// with an unknown preset or M outside 2 .. 64 throws, naming it.
struct CorrectedEntry {
  std::string preset;
  uint32_t grid = 0;
};
CorrectedEntry corrected_entry(const std::string& name);
/// The corrected fits `--frontier all` adds to the ladder.
inline constexpr const char* kFrontierCorrected[] = {"tiny+c4", "tiny+c8", "tiny+c16"};
/// Why a pack or corrected-fit entry cannot be made of these measured files ("" if it can, and
/// for a preset): "a spectral pack needs spectral RGL files; FILE: why" (pack_refusal) or "a
/// corrected fit needs plain RGL files; FILE: why" (compress::correction_refusal).
std::string entry_refusal(const std::string& entry, const std::vector<std::string>& measured);

}  // namespace facet::analysis
