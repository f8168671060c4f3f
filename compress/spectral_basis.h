// A low-rank spectral basis for the D tables — and, the same way, for the G tables, and for F
// and the diffuse shape Q of isotropic fits (compress.cpp, fit_spectral_bases; F and Q need a
// version 8 file, which also keeps the coefficients in f16) — our extension beyond the paper: neighbouring
// bands' normalised D tables are nearly the same, so the stacked matrix M (bands × D entries)
// is approximated by a truncated SVD, M ≈ C·B with B (k × entries, orthonormal rows) stored
// once and C (bands × k) per band. The SVD is of the rows scaled to unit norm (every band
// counts alike), and k is the smallest rank at which every band's relative residual
// |D_b − C_b·B| / |D_b| is at most `tol`, capped at `max_rank` (a global energy criterion let
// a few bands with an unusual D lose most of it). Coefficients are the least-squares fit to
// the rows as stored (f16-rounded where the file is f16). Reconstructed tables are clamped at
// 0 (the model needs D ≥ 0); the fit of the other blocks is then redone with D frozen
// (fitter.h, freeze_d) so ρs, F, G, ρd absorb what the truncation changed. The fit's own D and
// F bases are weighted (fit_table_basis's weights: what each entry costs the fit), their rank
// chosen in that norm (spectral_fit.cpp).
#pragma once

#include <vector>

#include "compress/factored_model.h"

namespace facet::compress {

struct DBasis {
  int rank = 0;                 ///< 0: no basis (every band stores its own D)
  int entries = 0;              ///< D entries per band
  std::vector<float> basis;     ///< rank × entries
  std::vector<float> coeffs;    ///< bands × rank
  double energy_fraction = 1;   ///< retained energy (of the unit-norm rows)
  double max_residual = 0;      ///< largest relative residual of a band
  std::vector<double> singular_values;
};

/// half: the basis rows are quantised as the f16 file stores them before the coefficients are
/// computed (least squares on the stored rows).
DBasis fit_d_basis(const std::vector<BandTables>& bands, int max_rank, double tol, bool half);
/// The same for any per-band table of one size (compress.cpp also fits one to G).
/// signed: tables of either sign (a residual's log ratio), reconstructed without the clamp.
/// half_coefficients: each row's coefficients over the bands rounded as a version 8 file stores
/// them (one f16 vector; fbrdf_file.h), after they are fitted.
/// weights (optional, one per entry of every band): the fit in their norm. The rank is the
/// smallest (≤ max_rank) at which the SVD's rows, with weighted least-squares coefficients,
/// keep every band's weighted misfit Σ_e w_be (t_be − C_b·B_e)² within `tol` (the weights'
/// scale says what tol means); the basis is then the weighted least-squares one at that rank
/// (alternating least squares from the SVD's, Srebro & Jaakkola 2003), and so are the
/// coefficients. The fit weighs what a change of each entry costs it (fitter.h,
/// table_curvature), so that an entry the data see little does not take the rows from one they
/// see much.
DBasis fit_table_basis(const std::vector<std::vector<float>>& tables, int max_rank, double tol, bool half,
                       bool signed_values = false, bool half_coefficients = false,
                       const std::vector<std::vector<double>>* weights = nullptr);
/// Band b's table from the basis (clamped at 0 unless signed_values).
std::vector<float> reconstruct_d(const DBasis& basis, size_t band, bool signed_values = false);

}  // namespace facet::compress
