// The fit of the factored model (one lobe or several, factored_model.h) to resampled data
// (METHOD.md "Fitting procedure"): alternating (block-coordinate) weighted least squares, one
// independent fit per band, bands in parallel. E = Σ_j w_j (ρM_j − ρ*_j)², w = wV·wI·wC (weights.h).
//
// What the paper leaves open, and what we do:
//  - Blocks, in this order per sweep: D, F, G, ρs, ρd. Every sample sits on one (θh, φh) node
//    and one θd node (grid.h; with a narrowing table the node sits at tan θh = W(θd)·tan θh',
//    θh' the D node, so this still holds), so each D entry and each F entry is the exact 1-D weighted least
//    squares minimiser over the samples that depend on it, and the entries of a block do not
//    interact: the block update is the exact block minimiser. ρs and ρd are exact scalar
//    minimisers. E cannot increase in these updates.
//  - Positivity: every entry and scalar is kept >= 0 by projection; for a 1-D convex quadratic
//    the clamped minimiser is the exact constrained minimiser, so monotonicity survives.
//  - G appears twice (G(θi)·G(θo)) and is linearly interpolated between its nodes: the G block
//    is a Gauss-Newton step on all free G nodes at once (normal equations, n_G × n_G, solved by
//    LDLT with a 1e-9 relative diagonal damping), projected onto the shape constraint below,
//    then accepted only if E does not increase; otherwise the step is halved up to 12 times
//    and, failing that, G is left unchanged. The last G node (θ = π/2) is fixed at 0 (see
//    factored_model.h).
//  - The shape of G (ours): non-increasing in θ, and falling between neighbouring nodes no
//    faster than cos²θ: G_{k-1}·(cos θ_k / cos θ_{k-1})² <= G_k <= G_{k-1}. Why: near a sharp
//    specular peak θi ≈ θo ≈ θd, so the data fix only the product F(θd)·G(θd)², not the split.
//    Unconstrained, the fit drifts into F huge / G tiny at grazing (measured: the paper preset on
//    a GGX α = 0.005 conductor had G = 2e-6 next to 0.26 and F rising 5e6-fold over one node);
//    F and G are interpolated on different axes, so off the grid such a split returns values up
//    to 10² (synthetic files) or 10⁹ (measured ones) times the largest value in the data. Smith's
//    G1 of any roughness falls no faster than cos θ; cos² leaves room for a second shadowing
//    term (the Morpho ridges: with cos θ its tails were 40 % worse, with cos² 3 %), and rules
//    out the collapse. bench_fit and tests/compress/test_fit_inputs.cpp measure the result.
//  - Scale ambiguity: after each sweep D is normalised to ∫D(h) cos θh dh = 1, F to max F = 1
//    (not F(0): a structural colour can have F(0) ≈ 0 in some bands), G to G(0) = 1, and the
//    scales go into ρs (the product, hence E, is unchanged; the step is skipped if a scale is
//    not positive and finite). Neighbouring bands' tables then have comparable scales, which
//    the spectral basis (spectral_basis.h) relies on.
//  - Initialisation (cold): F ≡ 1, G(θ) = cos θ (so G(θi)G(θo)/(cos θi cos θo) = 1), ρs = 1,
//    D = 0, ρd = the 10th percentile of the band's valid values (a floor the data rarely go
//    below; a constant band is then fitted exactly at once); the first D update then sets D
//    to the weighted mean of ρ* − ρd in each cell. Warm start: the previous band's fit.
//  - Stopping: when a sweep lowers E by less than `rel_tol`·E, or by less than
//    `abs_tol`·Σ w ρ*² (a change of the relative squared error too small to matter; 1e-7 by
//    default), or E/Σ w ρ*² < 1e-14 (exact to the float precision of the data), or after
//    `max_sweeps`.
//  - Invalid samples (masked in resample.h: below the horizon, grazing, NaN, Inf, negative,
//    huge) have w = 0. Table entries that no valid sample touches are filled after the fit
//    from the nearest θh node with data in the same φh column (D) or the nearest θd node (F),
//    so evaluation has no holes; they do not change E.
//  - Several lobes (ours, factored_model.h): K lobes, each a D, F, G and ρs of its own, ρd in
//    lobe 0. Fitted greedily — lobe 0 as above, then each further lobe by the same block
//    updates on the residual of the lobes before it, with the weights of the data themselves
//    (so E is always the whole model's error) — then back-fitted: every lobe in turn re-fitted
//    on the residual of all the others, for `lobe_rounds` rounds. Several lobes are always
//    fitted with the log-error weight (weights.h, WeightParams::log_error), whatever the
//    preset's: the paper's weights give grazing pairs almost no say (wI → cos², wC → (αx)^-p),
//    and a further lobe fitted on a residual then grows unchecked where no data weigh (a gold
//    GGX RGB file, three lobes: 5.7·10⁴ times its data at 87°; with the log-error weight 0.98,
//    and the Morpho image error 5.9 % against 8.5 %). A further lobe's F is kept within five
//    decades of its largest value (further_lobe_f_floor, below, says why): the clamped
//    minimiser is exact under the bound the update sets, but that bound moves with max F, so
//    there E may rise by what the clamp adds at the nodes below it. Each lobe is normalised as
//    above, so a lobe's tables are as alike from band to band as one lobe's are, and every
//    lobe gets spectral bases of its own (spectral_fit.h, weighted by table_curvature).
//  - The diffuse shape (ours, factored_model.h; FitterOptions::diffuse_shape): ρd·Q(θi)·Q(θo),
//    Q on G's elevation nodes, fitted after ρd in every sweep of lobe 0 by a projected
//    Gauss-Newton step on its nodes (Q ≥ 0 and non-increasing in θ: a base only dims toward
//    grazing; halved until E does not increase, as for G), started
//    at Q ≡ 1 and normalised to Q(0) = 1 with the scale in ρd; ρd's update weighs each sample by
//    its Q(θi)·Q(θo). A node no data touch takes its nearest touched neighbour's value.
//  - Arithmetic: tables, per-sample G caches and sums in double (data and weights in float);
//    the sums run in a fixed order, so a band's fit is deterministic whatever the thread count.
#pragma once

#include <vector>

#include "compress/factored_model.h"
#include "compress/resample.h"
#include "compress/weights.h"

namespace facet::compress {

struct FitterOptions {
  int max_sweeps = 50;
  double rel_tol = 1e-5;      ///< stop when a sweep lowers E by less than this fraction of E
  double abs_tol = 1e-7;      ///< ... or by less than this fraction of Σ w ρ*² (negligible)
  bool warm_start = true;     ///< initialise each band from its neighbour (within a chain)
  int chains = 32;            ///< independent warm-start chains of neighbouring bands: fixed, so
                              ///< the result does not depend on the thread count; 32 lets a fit of
                              ///< a database file (195 bands) use up to 32 cores. Measured on the
                              ///< 111 MB Morpho file, default preset, 2 cores: CPU time 97 s with
                              ///< 32 chains, 101 s with 8; nrmse_cos 0.184 and 0.192.
  bool record_blocks = false; ///< record E after every block update (tests)
  bool freeze_d = false;      ///< keep D as given (re-fit the rest after a basis projection)
  bool freeze_g = false;      ///< keep G as given (re-fit after G's basis projection)
  bool freeze_f = false;      ///< keep F as given (re-fit after F's basis projection)
  bool freeze_q = false;      ///< keep the diffuse shape Q as given (re-fit after Q's basis projection)
  /// F ≥ f_floor · max F after each F update (0: F ≥ 0 only); fit_band_lobes sets it to
  /// further_lobe_f_floor for every lobe but the first.
  double f_floor = 0;
  /// A further lobe's F spans at most five decades. Without the bound, on a coloured plastic of
  /// 195 bands (the RGL acquisition) a second lobe took ρs 1e6 and F 6e-8 at normal incidence
  /// in the bands where the base's colour changes: a lobe held by its ρs, which f16 (its step
  /// 6e-8 of a vector's largest value) stores to 100 % and whose F, from band to band, no
  /// low-rank basis holds (log-RMSE 0.155 with rank-4 bases, one lobe 0.037; with the bound and
  /// the weighted projection of spectral_fit.cpp, 0.025). On a rough copper (three bands, F per
  /// band) three lobes read 0.063 without it, 0.0046 with it (one: 0.0049). The first lobe is
  /// free: it carries the data's own range (the glossy stand-in's peak grows 2·10⁴× toward
  /// grazing, and a bound on its F took that fit from log-RMSE 0.042 to 0.58).
  double further_lobe_f_floor = 1e-5;
  bool fit_rho_d = true;      ///< false: ρd stays as given (0 from a cold start): a further lobe
  bool diffuse_shape = false; ///< fit ρd·Q(θi)·Q(θo) (factored_model.h) instead of a constant ρd
  int lobes = 1;              ///< K, the lobes of the model (fit_band_lobes)
  int lobe_rounds = 2;        ///< back-fitting rounds over all lobes after the greedy pass
  int lobe_round_sweeps = 4;  ///< sweeps of each lobe's fit in a back-fitting round
  WeightParams weights;
  bool progress = true;
};

struct TracePoint {
  double seconds = 0;  ///< since the start of this band's fit
  double E = 0;
};

struct BandFit {
  BandTables tables;                  ///< lobe 0 (with ρd)
  std::vector<BandTables> extra_lobes;  ///< lobes 1 .. K−1 (ρd = 0)
  std::vector<BandTables> lobes() const;  ///< all K
  double E = 0;           ///< final weighted error
  double E_data = 0;      ///< Σ w ρ*² (for a relative error E / E_data)
  double rho_bar = 0;
  int sweeps = 0;
  bool converged = false;
  std::vector<TracePoint> trace;      ///< E at start and after each sweep
  std::vector<double> block_trace;    ///< E after every block update (record_blocks)
  std::vector<int> block_ids;         ///< which block: 0 D, 1 F, 2 G, 3 ρs, 4 ρd, 5 normalise, 6 Q
  int g_rejected = 0;                 ///< G steps that found no decrease
  size_t valid = 0;                   ///< samples with w > 0
};

/// Fit one band. `init` (optional) warm-starts from given tables (and with freeze_d keeps D).
/// `offset` (optional, one value per sample): what other lobes of the model already give
/// there; the tables are then fitted to values − offset, with the weights of the values
/// themselves, so E is the whole model's error (a lobe of a sum, fitted block by block).
BandFit fit_band(const SampleSet& s, const float* values, const FitterOptions& opt,
                 const BandTables* init = nullptr, const float* offset = nullptr);

/// ρd + ρs·D·F·G(θi)·G(θo)/(cos θi cos θo) of one band's tables at every sample (no clamp):
/// what a lobe contributes, the `offset` of the others.
void lobe_values(const SampleSet& s, const BandTables& t, std::vector<float>& out);

/// Fit K = opt.lobes lobes to one band (K = 1: fit_band). From a cold start, greedily: lobe 0
/// with ρd, then each further lobe on the residual of those before it (fit_band's offset);
/// from `init` (K tables: a neighbouring band's, or the tables after a basis projection with
/// freeze_d / freeze_g) the lobes as given. Then `lobe_rounds` rounds of back-fitting, each
/// lobe re-fitted on the residual of all the others (Hastie & Tibshirani's backfitting; E
/// cannot increase, every lobe's fit being a descent from where it is).
BandFit fit_band_lobes(const SampleSet& s, const float* values, const FitterOptions& opt,
                       const std::vector<BandTables>* init = nullptr);

/// How much a change of each entry of one lobe's D or F costs a band's fit. With the other
/// tables fixed, E is quadratic in F and separable over its nodes: E(F + Δ) = E(F) + gᵀΔ +
/// Σ_m f[m]·Δ_m², f[m] = Σ_j w_j a_j² over the samples of node m (a_j what the lobe gives there
/// per unit of F: half the Hessian, which is diagonal), and g = 0 at the block's minimiser;
/// the same for D's cells. At the lobe's tables, with the weights the fit used (several lobes:
/// the log-error weight). The spectral bases weigh their projection by it (spectral_fit.h).
/// e_data: the band's Σ w ρ*², to compare bands.
struct TableCurvature {
  std::vector<double> d, f;
  double e_data = 0;
};
TableCurvature table_curvature(const SampleSet& s, const float* values, const FitterOptions& opt,
                               const BandTables& lobe);

/// `later`, a fit of a band started from `earlier`'s tables (fit_bands' init), made the
/// continuation of it: its trace after earlier's on one clock, their sweeps summed.
void continue_fit(const BandFit& earlier, BandFit& later);

/// Fit every band of a resampled data set (in parallel chains, fit_band_lobes each). init:
/// optional starting tables, [band][lobe], used instead of warm-starting.
std::vector<BandFit> fit_bands(const Resampled& data, const FitterOptions& opt,
                               const std::vector<std::vector<BandTables>>* init = nullptr);

}  // namespace facet::compress
