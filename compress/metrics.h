// BRDF-space errors of a fitted model against the BRDF it was fitted to, on a validation set
// of direction pairs that does not depend on the fit grid (so presets with different grids are
// compared on the same pairs). Half the pairs are uniform over hemisphere × hemisphere, half
// have wo drawn by the reference's own importance sampler (where the BRDF has its energy, the
// peaks included); fixed seed.
// Measures (REFERENCES.md §5), per band and pooled, with c = cos θi cos θo:
//   rmse       sqrt(mean(((fm − fr)·c)²))               cosine-weighted RMSE
//   nrmse      rmse / sqrt(mean((fr·c)²))                the same relative to the signal
//   log_rmse   sqrt(mean((ln(1 + fm·c) − ln(1 + fr·c))²)) log-RMSE of cosine-weighted values
//   rel_p50/90/99  percentiles of |fm − fr| / (fr + ε), ε = 1e-3 · mean fr of the band
// and the same split into "grazing" (θi or θo > 80°) and the rest. Pairs where the reference is
// not finite are skipped (and counted).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "brdf/brdf.h"

namespace facet::compress {

struct ValidationSet {
  std::vector<Vec3> wi, wo;
  size_t size() const { return wi.size(); }
};
ValidationSet make_validation_set(const Brdf& reference, int pairs, uint64_t seed = 20261213);

struct ErrorStats {
  double rmse = 0, nrmse = 0, log_rmse = 0, rel_p50 = 0, rel_p90 = 0, rel_p99 = 0;
  uint64_t count = 0;
};

struct BrdfErrors {
  std::vector<ErrorStats> per_band;
  ErrorStats overall, grazing, non_grazing;
  uint64_t skipped = 0;  ///< (pair, band) values where the reference was not finite
};

/// Errors of `model` against `reference` at the given wavelengths (reference evaluated with
/// eval_bands when its bands are exactly these wavelengths, else with eval).
BrdfErrors brdf_errors(const Brdf& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set);

}  // namespace facet::compress
