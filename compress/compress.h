// The compression layer's entry points for the layers above (renderer, app): fit any BRDF
// into the factored model (METHOD.md) with a report, fit a measured file (or reuse a cached
// fit), and load and describe compressed .fbrdf files.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "brdf/measured_file.h"
#include "compress/factored_model.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "compress/residual.h"
#include "compress/report.h"
#include "compress/spectral_basis.h"

namespace facet::compress {

struct CompressOptions {
  std::string preset = "default";  ///< "paper" or "default" (see compress/presets.h)
  float lambda_min = 0.f;          ///< sensor range (nm): bands outside it, but the nearest
  float lambda_max = 1e30f;        ///<   neighbour on each side, are not loaded or fitted
  std::string cache_dir;           ///< where fits are cached by content hash; empty: no cache
  int threads = 0;                 ///< 0: all cores
  bool progress = true;
};

/// The factored model of a measured file (.bsdf or .binary), fitted now or taken from the cache.
BrdfPtr compressed_from_file(const std::string& measured_path, const CompressOptions& options);
/// Load a compressed file written by `facet fit`.
BrdfPtr load_fbrdf(const std::string& path);
/// Multi-line summary of an .fbrdf file for `facet info`.
std::string describe_fbrdf(const std::string& path);
/// True if the file starts with the .fbrdf magic.
bool is_fbrdf(const std::string& path);
/// Any material file facet reads — RGL .bsdf, MERL .binary, compressed .fbrdf — the reader
/// chosen by the file's magic bytes; errors name the file and what was wrong.
BrdfPtr load_material_file(const std::string& path, const LoadOptions& options = {});
/// `facet info`'s multi-line summary of any of them.
/// `loaded`: the material as the caller already loaded it (its memory to render is read from
/// it); null: loaded here.
std::string describe_material_file(const std::string& path, const Brdf* loaded = nullptr);

/// Everything a fit can be told. The preset gives the grid, precision, basis and fitter
/// settings; the optional overrides replace parts of it (tests, experiments).
struct FitOptions {
  std::string preset = "default";
  float lambda_min = 0.f, lambda_max = 1e30f;  ///< band range (plus one neighbour each side)
  std::vector<float> wavelengths;  ///< where to fit a model without bands (default: 550 nm)
  int threads = 0;                 ///< 0: all cores
  bool progress = true;
  int validation_pairs = 16384;    ///< 0: skip the BRDF-space error report
  std::string input_name;          ///< for the report
  std::string input_file;          ///< the measured file fitted (for the like-for-like ratio)
  uint64_t input_bytes = 0;        ///< without input_file: the input's size (0: the resampled data)
  // Overrides.
  const GridSpec* grid = nullptr;
  const FitterOptions* fitter = nullptr;
  int max_rank = -1;               ///< -1: the preset's (D's basis)
  int g_max_rank = -1;             ///< -1: the preset's (G's basis)
  int f_max_rank = -1;             ///< -1: the preset's (F's basis; 0: none, a version 4–7 file)
  int q_max_rank = -1;             ///< -1: the preset's (the diffuse shape's basis)
  double band_tol = -1;            ///< < 0: the preset's; 0: fit every band (band_selection.h)
  int precision = -1;              ///< -1: the preset's; 0 f32; 1 f16
  int lobes = 0;                   ///< 0: the preset's
  int narrowing = -1;              ///< -1: the preset's; 0 off, 1 on (narrowing.h)
  int diffuse_shape = -1;          ///< -1: the preset's; 0 a constant ρd, 1 ρd·Q(θi)·Q(θo) (factored_model.h)
  /// A residual table fitted last (residual.h; theta_h 0: the preset's, which is none).
  ResidualSpec residual;
  /// Measure the input's symmetries (symmetry.h): no azimuth in D and G for isotropic data,
  /// the whole circle where there is no half-turn symmetry; false: the preset's grid as it is.
  /// With `grid` given, that grid is fitted as it is (the symmetry measured and reported only).
  bool detect_symmetry = true;
};

struct FitResult {
  FactoredModel model;             ///< what the file stores (quantised as stored)
  std::vector<LobeBases> bases;    ///< per lobe: D's and G's spectral bases (rank 0: none)
  Precision precision = Precision::F32;
  std::shared_ptr<const FactoredBrdf> brdf;
  std::vector<BandFit> fits;       ///< per band fit details (E traces, block traces)
  FitReport report;
};

/// Resample `brdf` on the preset's grid, fit every band, build the basis, measure the errors.
FitResult fit_brdf(const Brdf& brdf, const FitOptions& options);
/// Write the fit as an .fbrdf file (atomically), its report summary stored inside.
void save_fit(const FitResult& fit, const std::string& path);
/// `--target-error`: fit the presets of preset_ladder() from the smallest and return the first
/// whose BRDF-space error (nrmse_cos over the validation pairs) is at most `target`; `log` (may
/// be empty) hears one line per preset tried. None reaching it throws, naming each one's error.
FitResult fit_to_target(const Brdf& brdf, FitOptions options, double target,
                        const std::function<void(const std::string&)>& log = {});

/// Before minutes of fitting (`facet fit`, Python's facet.fit): the folder of the .fbrdf to
/// write exists; throws naming `out` and the folder otherwise.
void check_fit_output(const std::string& out);

/// Bands of `all` inside [lo, hi] plus the nearest one outside on each side.
std::vector<float> select_bands(std::span<const float> all, float lo, float hi);

}  // namespace facet::compress
