// The residual of a fitted model (factored_model.h, ResidualTable; issue 20): after the lobes,
// the log ratio of the data to the model as stored, fitted on a coarse 4-D grid of (θh', φh, θd,
// φd) by weighted least squares with the quadrilinear interpolant the evaluator uses, then
// stored as a spectral basis across bands. Ours (the factored model's literature stops at the
// lobes; a residual table over a low-rank model is the layered idea of REFERENCES.md §5):
//   minimise Σ_s w_s (r(x_s) − t_s)² + λ Σ_(n,m) (r_n − r_m)²,  t_s = ln((d_s·c_s + ε) / (m_s·c_s + ε)),
//   w_s = wV·wI · (d_s·c_s / (d_s·c_s + ε))²,
// d the data and m the model at the fit grid's samples, c = cos θi cos θo, ε the band's median of
// d·c times `floor` (the error counts relatively above it and fades below: a dark cell's ratio
// is noise). The second sum runs over neighbouring nodes along each axis (φh and φd wrap), λ is
// `lambda` times the mean diagonal of the normal equations: a node no sample reaches takes its
// neighbours' mean (a pair inside the data's domain may read it: the tables' edges at the
// horizon), and a table only a few samples pin stays smooth. Solved per band by conjugate gradients (Jacobi
// preconditioner, warm-started from the neighbouring band), bounded to ±kMaxLogResidual.
#pragma once

#include <string>

#include "compress/factored_model.h"
#include "compress/resample.h"

namespace facet::compress {

struct ResidualSpec {
  int theta_h = 0, phi_h = 0, theta_d = 0, phi_d = 0;  ///< the residual grid (theta_h 0: no residual)
  int max_rank = 8;       ///< the spectral basis's largest rank
  double rank_tol = 0.05; ///< ... and the largest relative residual per band that fixes it
  double floor = 0.1;     ///< ε in the band's median d·c
  /// The smoothing weight in the mean diagonal. On the small Morpho file of
  /// test_preset_frontier.cpp (default + 24 × 12 × 16 × 6, rank 4) nrmse_cos reads 0.151 at
  /// 1e-3 (worse than no residual, 0.144: it fits the coarse file's interpolant on the grid's
  /// nodes), 0.136 at 0.03, 0.132 at 0.1, 0.131 at 0.3; the 111 MB file's image 5.5 % at 1e-3
  /// and at 0.1, 5.7 % at 0.3.
  double lambda = 0.1;
  bool enabled() const { return theta_h > 0; }
  std::string describe() const;
};

struct ResidualFit {
  ResidualTable table;
  double seconds = 0;
  double e_before = 0, e_after = 0;  ///< Σ_b Σ_s w_s t_s² before and Σ w (r − t)² after, on the grid (all bands)
  double max_basis_residual = 0;     ///< the basis's largest relative residual of a band
};

/// Fit the residual of `model` (which must carry none) to `data`; half: the basis rows as f16
/// stores them.
/// half_coefficients: the basis's coefficients rounded as a version 8 file stores them.
ResidualFit fit_residual(const FactoredBrdf& model, const Resampled& data, const ResidualSpec& spec, bool half,
                         bool half_coefficients = false);

}  // namespace facet::compress
