// The fit report: size and ratio, BRDF-space errors per band and overall (metrics.h), the
// error near grazing against the rest, E per sweep against wall time, timings, peak memory,
// and what was masked and why. Printed as text, written as JSON (nlohmann_json) and CSV.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compress/fitter.h"
#include "compress/metrics.h"
#include "compress/resample.h"

namespace facet::compress {

/// What the input size of a ratio is: a measured file's bytes of the bands fitted, a size the
/// caller gave (a hypothetical file), or the resampled data (analytic input).
enum class InputKind { File, Given, Resampled };

struct BandReport {
  float wavelength = 0;
  double E = 0, E_rel = 0, rho_bar = 0;
  int sweeps = 0, g_rejected = 0;
  bool converged = false;
  uint64_t valid = 0;
  float data_max = 0;  ///< the largest valid value of the band's data (the bound's reference)
  MaskCounts masked;  ///< value reasons of this band
  ErrorStats error;
  std::vector<TracePoint> trace;
};

/// The fit's key figures, one typed structure whatever the fit came from: FitReport::summary() of a
/// fit run now, or FitSummary::from_json of a stored report (the fit cache's sidecar, a batch
/// task's result). Every reader of a fit's figures (facet run's report and frontier, the batch
/// summary, bench_fit) reads this, never the report's JSON keys one by one.
struct FitSummary {
  std::string input, input_description, preset, grid, precision;
  uint64_t bands = 0;
  int basis_rank = 0, lobes = 1;
  uint64_t input_bytes = 0, input_file_bytes = 0, output_bytes = 0, no_data_nodes = 0;
  double ratio = 0, total_seconds = 0, peak_rss_mb = 0;
  ErrorStats overall, peak, grazing, rest;  ///< error.overall, .peak, .grazing_above_80deg, .rest
  bool bound_checked = false, bound_ok = true;
  double bound_max_ratio = 0, bound_limit = 0;

  /// The same keys as FitReport::to_json (those the summary holds): from_json reads it back.
  nlohmann::json to_json() const;
  /// Read from a fit report's JSON (FitReport::to_json, or to_json above); a key missing or of
  /// the wrong type fails naming `where` (the file it came from), the key, what was expected
  /// and what was found.
  static FitSummary from_json(const nlohmann::json& report, const std::string& where);
};

struct FitReport {
  std::string input, input_description, preset, preset_summary, grid, precision;
  int rank = 0;
  double rank_energy = 1;
  double rank_residual = 0;      ///< largest relative D residual of a band under the basis
  int g_rank = 0;                ///< G's basis rank (0: none)
  double g_rank_residual = 0;    ///< largest relative G residual of a band under its basis
  int lobes = 1;                 ///< K (factored_model.h)
  /// Where the lobe count was selected (Preset::select_isotropic_lobes): the log-RMSE of the
  /// fit with 1, 2, ... lobes on selection_pairs pairs, up to the first count that did not pay
  /// (or the preset's most); empty: the preset's count, not selected.
  std::vector<double> lobe_selection;
  /// Counts refused when fitted on every band (compress.cpp, choose_lobes): the log-RMSE of each
  /// on the subset's bands and pairs, from the count selected down.
  std::vector<double> lobe_recheck;
  uint64_t selection_pairs = 0;
  uint64_t selection_bands = 0;  ///< the bands the counts were compared on (all, or a spread of them)
  std::string residual;          ///< the residual table (residual.h): its grid and rank; empty: none
  double residual_seconds = 0;
  double residual_e_before = 0, residual_e_after = 0;  ///< its weighted log misfit on the grid, before and after
  double residual_basis_residual = 0;  ///< its spectral basis's largest relative residual of a band
  double rotation_asymmetry = -1;   ///< measured (symmetry.h); -1: not measured
  double half_turn_asymmetry = -1;  ///< measured (symmetry.h); -1: not measured
  double d_azimuth_period = 0;      ///< D's φh period fitted (π: half-turn symmetric, 2π: not)
  std::vector<std::pair<int, int>> lobe_ranks;  ///< per lobe: D's and G's basis ranks
  InputKind input_kind = InputKind::Resampled;
  uint64_t input_bytes = 0;      ///< like for like: the bytes of the input that hold the bands fitted
  uint64_t input_file_bytes = 0; ///< the whole input file (or input_bytes if not a file)
  uint64_t output_bytes = 0;
  double ratio = 0;
  uint64_t grid_nodes = 0, fitted_samples = 0;
  /// The input's bands in the fitted range, and those the fit holds (band_selection.h: the
  /// others within band_tol of linear interpolation between them; the errors are measured at
  /// every one of the input's bands).
  uint64_t input_bands = 0;
  double band_tol = 0;
  double band_selection_seconds = 0;
  MaskCounts geometry, values;   ///< node masks (horizon, grazing) and value masks (all bands)
  uint64_t no_data_nodes = 0;    ///< fit nodes where the input holds no measurement (masked)
  bool bound_checked = false;
  BoundCheck bound;              ///< the model's largest value over the data's (metrics.h)
  LocalBoundCheck local_bound;   ///< the model over the data's local maximum (metrics.h; with bound)
  double resample_seconds = 0, fit_seconds = 0, basis_seconds = 0, metrics_seconds = 0,
         total_seconds = 0;
  double peak_rss_mb = 0;
  double cpu_seconds = 0;        ///< user + system CPU time of the process during the fit
  int threads = 0;
  uint64_t validation_pairs = 0;
  BrdfErrors errors;
  std::vector<BandReport> bands;

  nlohmann::json to_json(bool with_traces = true) const;
  /// The key figures (FitSummary::from_json(to_json()) gives the same).
  FitSummary summary() const;
  /// Short JSON (the key figures) stored inside the .fbrdf file.
  std::string stored_summary() const;
  std::string text() const;
  std::string input_kind_text() const;
  nlohmann::json bound_json() const;
  nlohmann::json local_bound_json() const;
  /// DIR/fit_report.json, DIR/fit_bands.csv (per band), DIR/fit_trace.csv (E per sweep).
  void write(const std::string& dir) const;
};

/// Peak resident memory of this process so far (getrusage), MB.
double peak_rss_mb();
/// User + system CPU time of this process so far (getrusage), seconds.
double process_cpu_seconds();
nlohmann::json to_json(const ErrorStats& e);
nlohmann::json to_json(const MaskCounts& m);

}  // namespace facet::compress
