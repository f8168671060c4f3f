// BRDF-space errors of a fitted model against the BRDF it was fitted to, on a validation set
// of direction pairs that does not depend on the fit grid (so presets with different grids are
// compared on the same pairs), and the bound check of the fitted model (issue 9).
//
// The validation pairs come in four strata of equal share, fixed seed:
//  - uniform: wi and wo uniform over the hemisphere;
//  - sampler: wo from the reference's own importance sampler (for RGL files the data's warp;
//    for MERL files only cosine-weighted, which is why the next stratum exists);
//  - peak: half vectors near the normal, whatever the reference's sampler: half with θh drawn
//    as MERL bins it (θh = (π/2)·u², u < 0.5, θd < 80°), half from the fitted model's own D
//    (its specular lobe; this finds off-normal and anisotropic peaks);
//  - grazing: one direction at θ ∈ [80°, 89.9°], the other uniform or near its mirror
//    direction (where a fit with an F–G split at grazing overshoots).
// Reported classes, disjoint: "grazing" = θi or θo > 80° (any stratum); "peak" = the rest of the
// peak stratum; "rest" = the rest of the uniform and sampler strata.
// Measures (REFERENCES.md §5), per band and pooled, with c = cos θi cos θo:
//   rmse       sqrt(mean(((fm − fr)·c)²))               cosine-weighted RMSE
//   nrmse      rmse / sqrt(mean((fr·c)²))                the same relative to the signal
//   log_rmse   sqrt(mean((ln(1 + fm·c) − ln(1 + fr·c))²)) log-RMSE of cosine-weighted values
//   rel_p50/90/99  percentiles of |fm − fr| / (fr + ε), ε = 1e-3 · mean fr of the band
// Reference values that the fit masks (no data, NaN, Inf, negative, huge: resample.h) are
// skipped here too, and counted.
// Bound: the model at each validation pair, over the largest valid value of the band in the
// data it was fitted to — the resampled grid values and the reference at every pair checked
// inside the fit's domain (θ <= 89.43°, resample.h: a measured file is its data wherever it is
// evaluated, between the grid's nodes too) — the largest such ratio, over pairs up to
// θ = 89.9°, is the fit's overshoot (kFitBoundFactor).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "brdf/brdf.h"
#include "compress/factored_model.h"

namespace facet::compress {

/// A fitted model must nowhere exceed this factor times the largest valid value of the band's
/// data (issue 9). Why 2: a fit that follows its data reproduces them at the grid nodes, and
/// between nodes each table is linearly interpolated, so each factor stays inside the range of
/// its neighbouring entries; where D, F and G all rise toward the same corner (a peak between
/// nodes) the product can exceed the largest node value, but by the factors' own variation
/// over one cell, which a grid that resolves the data keeps well under 2 (measured on sharp
/// conductors, dielectrics and plastics with α down to 0.005, MERL files with and without
/// grazing holes: at most 1.0, at the edge of the data). A fit above it has split F and G in a
/// way the data do not support, or extrapolates where no data pair carried weight; the report
/// flags it, and the fit clamps the stored model at this factor (BandTables::fr_max).
constexpr double kFitBoundFactor = 2.0;

enum class Stratum : uint8_t { Uniform = 0, Sampler = 1, Peak = 2, Grazing = 3 };

struct ValidationSet {
  std::vector<Vec3> wi, wo;
  std::vector<Stratum> stratum;
  size_t size() const { return wi.size(); }
};
/// `model` (optional) is the fitted model whose specular lobe drives half of the peak stratum.
ValidationSet make_validation_set(const Brdf& reference, const FactoredBrdf* model, int pairs,
                                  uint64_t seed = 20261213);

struct ErrorStats {
  double rmse = 0, nrmse = 0, log_rmse = 0, rel_p50 = 0, rel_p90 = 0, rel_p99 = 0;
  uint64_t count = 0;
};

struct BrdfErrors {
  std::vector<ErrorStats> per_band;
  ErrorStats overall, peak, grazing, rest;
  uint64_t skipped = 0;   ///< (pair, band) values where the reference was unusable
  uint64_t no_data = 0;   ///< pairs where the reference holds no measurement (skipped)
  std::vector<float> reference_max;  ///< per band: the largest usable reference value seen
                                     ///< inside the fit's domain (cos θ >= kGrazingCos)
};

/// A BRDF's values on a validation set: [pair][band] at the given wavelengths (eval_bands when
/// its bands are exactly these wavelengths, else eval), and whether its data cover each pair.
struct SampledValues {
  size_t bands = 0;
  std::vector<float> values;
  std::vector<uint8_t> has_data;
};
SampledValues sample_values(const Brdf& brdf, std::span<const float> wavelengths, const ValidationSet& set);

/// Per band, the largest usable value inside the fit's domain (cos θ >= kGrazingCos).
std::vector<float> reference_max(const SampledValues& reference, const ValidationSet& set);

/// Errors of `model` against `reference` at the given wavelengths.
BrdfErrors brdf_errors(const Brdf& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set);
/// The same with the reference's values already sampled on `set` (so several models, or a
/// model before and after a change, are compared without evaluating the reference again).
BrdfErrors brdf_errors(const SampledValues& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set);

/// The model's largest value over the pairs, relative to data_max (per band, > 0).
struct BoundCheck {
  double max_ratio = 0;        ///< max over pairs and bands of fm / data_max[b]
  int band = -1;               ///< where it is
  Vec3 wi, wo;
  uint64_t over = 0;           ///< (pair, band) values above kFitBoundFactor · data_max
  bool ok() const { return max_ratio <= kFitBoundFactor * (1 + 1e-6); }  ///< 1e-6: the f32 clamp
};
BoundCheck check_bound(const Brdf& model, std::span<const float> data_max, const ValidationSet& set);

/// A dense set of near-mirror pairs at grazing (θi, θo ∈ [75°, 89.9°], within 10° of the
/// mirror azimuth), the region where an F–G split overshoots; for check_bound and the tests.
ValidationSet grazing_mirror_pairs(int pairs, uint64_t seed = 7);

}  // namespace facet::compress
