// A low-rank spectral basis for the D tables (our extension beyond the paper): neighbouring
// bands' normalised D tables are nearly the same, so the stacked matrix M (bands × D entries)
// is approximated by its rank-k truncated SVD, M ≈ C·B with B (k × entries, orthonormal rows)
// stored once and C (bands × k) per band. k is the smallest rank whose retained energy
// Σ_{i≤k} s_i² / Σ s_i² reaches `energy`, capped at `max_rank`. Reconstructed tables are
// clamped at 0 (the model needs D ≥ 0); the fit of the other blocks is then redone with D
// frozen (fitter.h, freeze_d) so ρs, F, G, ρd absorb what the truncation changed.
#pragma once

#include <vector>

#include "compress/factored_model.h"

namespace facet::compress {

struct DBasis {
  int rank = 0;                 ///< 0: no basis (every band stores its own D)
  int entries = 0;              ///< D entries per band
  std::vector<float> basis;     ///< rank × entries
  std::vector<float> coeffs;    ///< bands × rank
  double energy_fraction = 1;   ///< retained energy
  std::vector<double> singular_values;
};

/// half: the basis rows are quantised as the f16 file stores them before the coefficients are
/// computed (by projection onto the stored rows).
DBasis fit_d_basis(const std::vector<BandTables>& bands, int max_rank, double energy, bool half);
/// D of band b from the basis (clamped at 0).
std::vector<float> reconstruct_d(const DBasis& basis, size_t band);

}  // namespace facet::compress
