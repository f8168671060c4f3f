// BRDF-space errors of a fitted model against the BRDF it was fitted to, on a validation set
// of direction pairs that depends on the input alone — not on the fit grid, not on the fitted
// model (so presets, and a fit before and after a change, are scored on the same pairs, and a
// fit that misses a peak of the data is asked about it) — and the bound checks of the fitted
// model (issues 9 and 20).
//
// The validation pairs come in four strata of equal share, from a seed fixed per input
// (validation_seed: FNV-1a of the reference's bands and of its values at 16 fixed pairs):
//  - uniform: wi and wo uniform over the hemisphere;
//  - sampler: wo from the reference's own importance sampler (for RGL files the data's warp;
//    for MERL files only cosine-weighted, which is why the next stratum exists);
//  - peak: half with θh drawn as MERL bins it (θh = (π/2)·u², u < 0.5, θd < 80°) — half
//    vectors near the normal, whatever the reference's sampler; half where the reference's
//    own values are large (so off-normal and anisotropic peaks of the data are found): picked
//    without replacement from kPeakCandidates candidates per pair, each with probability
//    proportional to its band-averaged fr·cos θi·cos θo (eval_bands over the reference's
//    bands, or eval at 550 nm; Efraimidis–Spirakis keys). Half the candidates cover the
//    domain (θh = (π/2)·u² over the whole hemisphere — uniform in the square-root θh
//    coordinate of the default grids —, φh and φd over the whole circle, θd < 80°); the
//    other half lie around those drawn in proportion to their value (the half vector turned
//    by 0.005–0.2 rad), so a lobe narrower than the first half's spacing gets candidates too;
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
// Bound (global): the model at each validation pair, over the largest valid value of the band
// in the data it was fitted to — the resampled grid values and the reference at every pair
// checked inside the fit's domain (θ <= 89.43°, resample.h: a measured file is its data
// wherever it is evaluated, between the grid's nodes too) — the largest such ratio, over pairs
// up to θ = 89.9°, is the fit's overshoot (kFitBoundFactor). The fit clamps the stored model at
// this factor, so this check can only see what the clamp would cut.
// Bound (local, check_local_bound): the model at each validation pair inside the fit's domain
// over the largest valid resampled value at the 2^4 grid nodes of the cell that holds the
// pair (the nodes the interpolation uses), plus a floor (kLocalBoundFloor): an overshoot in
// the middle of the range, far below the global clamp, is seen there (kLocalBoundFactor).
// Pairs whose cell reaches a node the grid masks (below the horizon or beyond 89.43°) are
// not checked: the data do not surround them, and there even the reference itself exceeds
// the nodes' maximum several times (measured: up to 6x on a 16-node θd axis above 85°, as fr
// rises toward grazing between the last valid node and the pair); the global bound and the
// grazing stratum cover them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "brdf/brdf.h"
#include "compress/factored_model.h"
#include "compress/resample.h"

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
/// Reference evaluations per pair of the data-driven half of the peak stratum: that half is
/// an eighth of the pairs, so its candidates cost 2 × pairs evaluations of all bands (≈ 30 ms
/// for 16384 pairs of a measured file at ≈ 1 µs per pair), twice the error pass's own.
constexpr int kPeakCandidates = 16;

/// The validation pairs of `reference` (header comment). Depends on the reference, the count
/// and the seed only: the same arguments give the same pairs (the candidates are drawn in
/// order, evaluated in parallel into fixed slots, picked in order).
ValidationSet make_validation_set(const Brdf& reference, int pairs, uint64_t seed);
/// A seed fixed per input: FNV-1a of its band kind, its bands, and its values (all bands, or
/// at 550 nm) and data coverage at 16 fixed direction pairs. Not of its describe(): a file's
/// description holds its path, and the same data read from another path (a copy, a scratch
/// folder, another machine) must be scored on the same pairs.
uint64_t validation_seed(const Brdf& reference);
/// The seed of the selection pairs: pairs drawn as the validation pairs are, from another seed
/// of the same input, on which a fit chooses among its candidates (compress.cpp: how many
/// lobes), so that the validation pairs that report the chosen fit's error had no say in it.
inline uint64_t selection_seed(const Brdf& reference) { return validation_seed(reference) ^ 0x5e1ec7ed5e1ec7edull; }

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

/// The local bound (issue 20): a fit that follows its data reproduces them at the grid nodes,
/// and between nodes each table is linearly interpolated, so each factor stays within its
/// neighbouring entries: D·F, the factors on the cell's own coordinates (θh, φh; θd), is
/// multilinear over the cell and so at most the largest product at its corners — the data's
/// local maximum, up to the fit's error at those nodes. What can exceed it: G(θi)·G(θo)/(cos θi
/// cos θo), interpolated on G's own axis, while the pair's θi, θo lie between those of the
/// cell's corners (the factors that all peak toward the same corner: a few % where a cell
/// spans a few degrees, tens of % within a few degrees of 89.43°, where fr rises steeply), and
/// the fit's own misfit at the nodes where the data are not of the model's form (a
/// height-correlated G2, a Fresnel term split between F and G: tens of % near grazing). In
/// good fits of single-lobe analytic models these multiply to at most 1.33 (16×8×16×16 grid,
/// 4000 pairs) and 1.50 (the default preset, 16384 pairs) — GGX and Beckmann conductors with
/// α from 0.02 to 0.3 and anisotropic 0.05 × 0.3, a GGX dielectric, a Lambertian
/// (test_local_bound.cpp) —, the worst at 80–85°. 2 leaves a third of margin over those; a
/// ratio of 2 or more is the model inventing a value no neighbouring node holds: a table
/// entry out of line with its data (one D entry 30 times too large: a local ratio of 22.5,
/// while the global check stays at 0.42), or a product of entries that no data pair combined.
/// Found so (not failures of the check): a plastic — a diffuse base under a coat, whose
/// diffuse part darkens toward grazing where one ρd cannot — at 3.9, at 85–89° where the
/// model is 4–5x its data; the default fit of the small Morpho file (test_preset_frontier.cpp)
/// at 3.8 at normal incidence in its 400 nm band, where the model is 4x its data at the
/// nodes themselves (D's nodes next to the pole carry almost no fit weight, wV ∝ sin θh).
constexpr double kLocalBoundFactor = 2.0;
/// The floor added to the local maximum, as a fraction of the band's cosine-weighted mean
/// value m̄ = Σ wV·wI·v / Σ wV·wI over the valid grid values (≈ ∫∫ fr cos θi cos θo / π²
/// = ρ̄/π, the value of a Lambertian surface of the same mean albedo ρ̄, whatever the grid's
/// spacing). Why: where the data are (near) zero — a conductor without a diffuse term, far
/// from its lobe — a harmless model value is a huge ratio (measured: a Beckmann silver lobe's
/// fit leaves 2e-4 where its data are 1e-19 or 0, an infinite ratio without a floor), and the
/// fit's weights do not ask for relative accuracy there. An overshoot hidden under the floor
/// is below kLocalBoundFactor × 0.01 = 2 % of m̄: were it everywhere, 2 % of the surface's mean
/// albedo — not a visible error, and not what the check is for; above the floor the check is
/// relative to the data. 0.01: ten times what that Beckmann tail needs (7e-4 of m̄), and small
/// enough that a broken entry anywhere the data carry 2 % of their mean value is seen.
constexpr double kLocalBoundFloor = 0.01;

struct LocalBoundCheck {
  double max_ratio = 0;   ///< max over (pair, band) of fm / (local_max + floor)
  int band = -1;          ///< where it is
  Vec3 wi, wo;
  float model = 0, local_max = 0, floor = 0;  ///< the terms at that pair and band
  uint64_t over = 0;      ///< (pair, band) values above kLocalBoundFactor (NaN counts)
  uint64_t checked = 0;   ///< (pair, band) values checked (pairs inside the fit's domain whose
                          ///< cell's nodes are all kept and valid in that band)
  bool ok() const { return max_ratio <= kLocalBoundFactor; }
};
/// The local bound of `model` over the data it was fitted to (`data`: its resampled values;
/// the model's bands are data.wavelengths), at the pairs of `set` inside the fit's domain
/// (cos θi, cos θo >= kGrazingCos). The cell of a pair: its Rusinkiewicz angles through the
/// grid's Axis::lerp (both nodes, or the one at a clamped end; φh periodic; φd reduced to
/// [0, π) by reciprocity — swapping wi and wo adds π to φd, and the grid holds φd ∈ [0, π] —
/// and periodic with period π when the φd axis covers [0, π], as the default grids' does).
/// A pair is checked in a band only if all its cell's nodes are kept (not below the horizon,
/// not grazing) and valid (not NaN) in that band.
LocalBoundCheck check_local_bound(const Brdf& model, const Resampled& data, const ValidationSet& set);

/// A dense set of near-mirror pairs at grazing (θi, θo ∈ [75°, 89.9°], within 10° of the
/// mirror azimuth), the region where an F–G split overshoots; for check_bound and the tests.
ValidationSet grazing_mirror_pairs(int pairs, uint64_t seed = 7);

}  // namespace facet::compress
