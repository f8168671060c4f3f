// Fit presets. `paper` is exactly the source paper's configuration (METHOD.md "The paper's
// experiment"): grid θh 45 × φh 10 × θd 45 × φd 90, uniform, θh, θd ∈ [0, π/2], φh, φd ∈ [0, π],
// every band, 32-bit floats, each band fitted independently from a cold start, one lobe; the G
// table (its resolution is not in the paper) has 45 nodes like θd. `tiny`, `default` and
// `fine` are the size–error frontier (see presets.cpp for what each choice buys, measured):
// `tiny` and `default` one lobe on a coarser and the default grid, `fine` default's lobe with a
// residual table (residual.h); on isotropic data, whose lobes have no azimuth (symmetry.h), up to
// 2, 3 and 4 lobes (fine's with the residual), as many as the selection pairs ask for, on a θd
// axis of 36, 44 and 44 nodes.
#pragma once

#include <string>
#include <vector>

#include "compress/fbrdf_file.h"
#include "compress/fitter.h"
#include "compress/grid.h"
#include "compress/residual.h"

namespace facet::compress {

struct Preset {
  std::string name;
  GridSpec grid;
  Precision precision = Precision::F32;
  int max_rank = 0;            ///< spectral basis for D: 0 none, else at most this rank
  /// D's rank: the smallest at which no band's fit error E rises by more than this fraction
  /// when D is projected (to second order; spectral_fit.cpp, entry_weights)
  double rank_tol = 0;
  bool refit_after_basis = false;
  int g_max_rank = 0;          ///< spectral basis for G (a G of elevation and azimuth): 0 none
  double g_rank_tol = 0;       ///< ... its largest relative residual per band
  int f_max_rank = 0;          ///< spectral basis for F (version 8): 0 none
  double f_rank_tol = 0;       ///< ... its rank as D's (rank_tol)
  int q_max_rank = 0;          ///< spectral basis for the diffuse shape Q (version 8): 0 none
  double q_rank_tol = 0;       ///< ... its largest relative residual per band
  int refit_sweeps = 4;        ///< sweeps of the frozen-D re-fit after the basis projection
  /// Spectral data with bands of their own (a measured file; an analytic model is fitted at the
  /// wavelengths asked for): fit only the bands the data need (band_selection.h), the others
  /// within this of linear interpolation between them in the validation's log metric (0: every
  /// band).
  double band_tol = 0;
  /// Passes of every band's fit again from its own tables after the first (the fit's copy of
  /// the preset: set where bands were left out, compress.cpp, fit_brdf).
  int refine_passes = 0;
  int isotropic_lobes = 1;     ///< the most lobes for isotropic data (fitter.lobes: for the rest)
  /// Isotropic data: fit 1 .. isotropic_lobes lobes and keep the count whose log-RMSE on the
  /// selection pairs (metrics.h: make_selection_set, pairs of the input apart from the
  /// validation pairs) is lowest (compress.cpp, choose_lobes); false: isotropic_lobes always.
  /// The fit's copy of the preset keeps it set only where it applies the isotropic lobes (the
  /// input isotropic, no count, fitter or grid given: compress.cpp, choose_azimuth_axes).
  bool select_isotropic_lobes = false;
  int isotropic_theta_d = 0;   ///< θd nodes for isotropic data (0: the grid's)
  /// Isotropic data: every spectral basis's most rank (D, G), and F and Q held by bases of at
  /// most this rank too (0: the preset's ranks, F and Q per band).
  int isotropic_max_rank = 0;
  bool isotropic_diffuse_shape = false;  ///< ρd·Q(θi)·Q(θo) for isotropic data (fitter.diffuse_shape: for the rest)
  bool narrowing = false;      ///< measure and fit the lobes' narrowing toward grazing (narrowing.h)
  ResidualSpec residual;       ///< a residual table fitted last (residual.h; `fine` has one)
  FitterOptions fitter;
  std::string summary;         ///< one line for reports
};

Preset make_preset(const std::string& name);
/// Everything in a preset that changes a fit, as text (grid, precision, basis, fitter options,
/// weights) plus kFitterVersion: the fit cache keys on it.
std::string preset_fingerprint(const Preset& p);
/// The relative log-RMSE gain on the selection pairs for which a further lobe is kept
/// (Preset::select_isotropic_lobes; compress.cpp says why 5 %).
constexpr double kLobeGain = 0.05;
/// Bumped whenever the fitter's algorithm changes what it returns for the same options.
/// The bands a fit keeps (band_selection.h): every band left out within 10⁻³ of the linear
/// interpolation of its kept neighbours, in the validation's log metric ln(1 + f·cos θi): a
/// fifth of the lowest log-RMSE of the 195-band stand-ins' fits (0.0049, the rough blue
/// plastic), so it adds at most 2 % to it in quadrature (less to the others, 0.009 to 0.04).
constexpr double kBandTolerance = 1e-3;
constexpr int kFitterVersion = 11;  ///< 2: G shape constraint, no-data masking; 3: G(θ, φ); 4: lobes, symmetry; 5: narrowing; 6: diffuse shape; 7: residual; 8: isotropic lobe selection and θd; 9: bases for F, G of elevation and Q, f16 coefficients; 10: a further lobe's F floor, D and F bases weighted by the fit's curvature; 11: the bands the data need
std::vector<std::string> preset_names();
/// The presets on the size–error frontier, smallest first (`facet fit --target-error` walks it).
std::vector<std::string> preset_ladder();

/// A grid from resolutions (θh spacing uniform or square root), the paper's ranges; n_g_phi
/// azimuth nodes of G (1: G of elevation only, as the paper); f_phi_d: F of (θd, φd) on the φd
/// axis's nodes (false: F of θd, as the paper).
GridSpec make_grid(int n_theta_h, int n_phi_h, int n_theta_d, int n_phi_d, int n_g, bool sqrt_theta_h,
                   int n_g_phi = 1, bool f_phi_d = false);

}  // namespace facet::compress
