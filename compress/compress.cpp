// The compression facade: fit_brdf (resample → weights → fit → basis → errors → report), the
// content-hash fit cache, and the .fbrdf entry points (see compress.h).
#include "compress/compress.h"

#include "compress/corrected_fit.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "brdf/measured_file.h"
#include "brdf/util/error.h"
#include "compress/band_selection.h"
#include "compress/half.h"
#include "compress/fit_cache.h"
#include "compress/metrics.h"
#include "compress/resample.h"
#include "compress/residual.h"
#include "compress/narrowing.h"
#include "compress/spectral_fit.h"
#include "compress/symmetry.h"

namespace facet::compress {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

std::vector<float> select_bands(std::span<const float> all, float lo, float hi) {
  std::vector<float> out;
  int n = int(all.size()), first = -1, last = -1;
  for (int i = 0; i < n; ++i)
    if (all[i] >= lo && all[i] <= hi) {
      if (first < 0) first = i;
      last = i;
    }
  if (first < 0) {  // range between two bands (or outside): keep the bracketing ones
    int hi_i = 0;
    while (hi_i < n && all[hi_i] < lo) ++hi_i;
    first = std::max(0, hi_i - 1);
    last = std::min(n - 1, hi_i);
  } else {
    first = std::max(0, first - 1);
    last = std::min(n - 1, last + 1);
  }
  for (int i = first; i <= last && n > 0; ++i) out.push_back(all[i]);
  return out;
}

namespace {

// The preset with the options' overrides.
Preset preset_for(const FitOptions& opt) {
  Preset preset = make_preset(opt.preset);
  if (opt.grid) preset.grid = *opt.grid;
  if (opt.fitter) preset.fitter = *opt.fitter;
  if (opt.max_rank >= 0) preset.max_rank = opt.max_rank;
  if (opt.g_max_rank >= 0) preset.g_max_rank = opt.g_max_rank;
  if (opt.f_max_rank >= 0) preset.f_max_rank = opt.f_max_rank;
  if (opt.q_max_rank >= 0) preset.q_max_rank = opt.q_max_rank;
  if (opt.band_tol >= 0) preset.band_tol = opt.band_tol;
  if (opt.precision >= 0) preset.precision = Precision(opt.precision);
  if (opt.lobes > 0) preset.fitter.lobes = opt.lobes;
  if (opt.narrowing >= 0) preset.narrowing = opt.narrowing == 1;
  if (opt.diffuse_shape >= 0) preset.fitter.diffuse_shape = opt.diffuse_shape == 1;
  preset.fitter.progress = opt.progress;
  if (opt.residual.enabled()) preset.residual = opt.residual;
  return preset;
}

std::string input_label(const FitOptions& opt) { return opt.input_name.empty() ? "fit" : opt.input_name; }

// The wavelengths to fit: the input's own bands (all of them, or those the range selects plus
// a neighbour each side), or for a model without bands the ones asked for (550 nm by default).
// `native`: all of the input's own bands.
std::vector<float> bands_to_fit(const Brdf& brdf, const FitOptions& opt, bool& native) {
  auto own = brdf.bands();
  native = false;
  if (own.empty()) return opt.wavelengths.empty() ? std::vector<float>{550.f} : opt.wavelengths;
  if (brdf.band_kind() == BandKind::Rgb) {
    native = true;
    return {own.begin(), own.end()};
  }
  if (opt.lambda_min > own.back() || opt.lambda_max < own.front())
    fail(input_label(opt), ": the wavelength range [", opt.lambda_min, ", ", opt.lambda_max,
         "] nm lies outside the data's bands (", own.front(), " - ", own.back(), " nm)");
  std::vector<float> l = select_bands(own, opt.lambda_min, opt.lambda_max);
  native = l.size() == own.size();
  return l;
}

// The azimuth axes from the data's symmetries (symmetry.h): none for isotropic data, the
// preset's half circle where the input has the half-turn symmetry, the whole circle where not.
// Preset::select_isotropic_lobes stays set only where the isotropic lobes are applied (several,
// none asked for by the options).
void choose_azimuth_axes(const Brdf& brdf, const FitOptions& opt, Preset& preset, FitReport& rep) {
  const bool select = preset.select_isotropic_lobes;
  preset.select_isotropic_lobes = false;
  bool native;
  std::vector<float> lambdas = bands_to_fit(brdf, opt, native);
  if (!opt.detect_symmetry) return;
  Symmetry sym = measure_symmetry(brdf, lambdas);
  rep.rotation_asymmetry = sym.rotation;
  rep.half_turn_asymmetry = sym.half_turn;
  rep.d_azimuth_period = double(preset.grid.phi_h.hi) - preset.grid.phi_h.lo;
  if (opt.grid) return;  // a grid given is fitted as given (measured and reported all the same)
  if (sym.isotropic()) {
    preset.grid = isotropic_grid(preset.grid);
    if (preset.isotropic_theta_d > 0) preset.grid.theta_d.n = preset.isotropic_theta_d;
    if (!opt.fitter && opt.lobes <= 0) {
      preset.fitter.lobes = preset.isotropic_lobes;
      preset.select_isotropic_lobes = select && preset.isotropic_lobes > 1;
    }
    if (!opt.fitter && opt.diffuse_shape < 0) preset.fitter.diffuse_shape = preset.isotropic_diffuse_shape;
    if (const int r = preset.isotropic_max_rank; r > 0) {  // presets.cpp says why
      if (opt.max_rank < 0) preset.max_rank = std::min(preset.max_rank, r);
      if (opt.g_max_rank < 0) preset.g_max_rank = std::min(preset.g_max_rank, r);
      if (opt.f_max_rank < 0) preset.f_max_rank = r;
      if (opt.q_max_rank < 0) preset.q_max_rank = r;
    }
  } else if (!sym.half_turn_symmetric()) preset.grid = full_circle(preset.grid);
  rep.d_azimuth_period = double(preset.grid.phi_h.hi) - preset.grid.phi_h.lo;
}

// The lobes' narrowing toward grazing (narrowing.h), measured from the input where the preset
// asks for it and the grid has none yet.
void choose_narrowing(const Brdf& brdf, const FitOptions& opt, Preset& preset) {
  if (!preset.narrowing || !preset.grid.narrowing.empty()) return;
  bool native;
  std::vector<float> lambdas = bands_to_fit(brdf, opt, native);
  NarrowingEstimate est =
      estimate_narrowing(brdf, native ? std::span<const float>() : std::span<const float>(lambdas), preset.grid);
  preset.grid.narrowing = est.w;
}

// The input on the preset's grid; refuses an input with nothing valid to fit.
Resampled resample_input(const Brdf& brdf, const Preset& preset, const FitOptions& opt) {
  bool native;
  std::vector<float> lambdas = bands_to_fit(brdf, opt, native);
  // Checks the model would make only after the fit, made before it.
  validate_bands(native ? brdf.band_kind() : BandKind::Spectral, lambdas, input_label(opt));
  Resampled data = resample(brdf, preset.grid, native ? std::span<const float>() : std::span<const float>(lambdas),
                            opt.progress);
  if (native) data.kind = brdf.band_kind();
  if (std::none_of(data.values.begin(), data.values.end(), [](float v) { return !std::isnan(v); }))
    fail(input_label(opt), ": no valid data to fit: every value on the fit grid is ",
         data.no_data == data.samples.size() ? "a no-data cell" : "masked (no data, NaN, Inf, negative or huge)");
  return data;
}

LobeTables lobe_tables(const std::vector<BandFit>& fits) {
  LobeTables t;
  for (const auto& f : fits) t.push_back(f.lobes());
  return t;
}

FactoredModel assemble_model(const Brdf& brdf, const Resampled& data, const Preset& preset, const FitOptions& opt,
                             const LobeTables& tables) {
  FactoredModel m;
  m.grid = preset.grid;
  m.wavelengths = data.wavelengths;
  m.kind = data.kind;
  m.two_sided = brdf.two_sided();
  const size_t K = tables.empty() ? 1 : tables[0].size();
  m.extra_lobes.assign(K - 1, {});
  for (const auto& band : tables) {
    m.bands.push_back(band[0]);
    for (size_t k = 1; k < K; ++k) m.extra_lobes[k - 1].push_back(band[k]);
  }
  m.source = opt.input_name.empty() ? brdf.describe() : opt.input_name;
  return m;
}

// The residual table (residual.h), fitted last to the model as stored.
void fit_model_residual(const Resampled& data, const Preset& preset, FitResult& res) {
  const bool half = preset.precision == Precision::F16;
  ResidualFit rf = fit_residual(*res.brdf, data, preset.residual, half, half && writes_v8(preset));
  res.model.residual = std::move(rf.table);
  res.brdf = std::make_shared<FactoredBrdf>(res.model);
  FitReport& rep = res.report;
  const ResidualTable& r = res.model.residual;
  rep.residual = str(r.theta_h.n, "x", r.phi_h.n, "x", r.theta_d.n, "x", r.phi_d.n, " (theta_h' sqrt, phi_h, theta_d, phi_d), rank ", r.rank);
  rep.residual_seconds = rf.seconds;
  rep.residual_e_before = rf.e_before;
  rep.residual_e_after = rf.e_after;
  rep.residual_basis_residual = rf.max_basis_residual;
}

// The report's description of the fit: input, preset, grid, bases, and per band its fit.
void report_fit(const Brdf& brdf, const Resampled& data, const Preset& preset, const FitOptions& opt,
                const FitResult& res, int threads, FitReport& rep) {
  rep.input = opt.input_name.empty() ? "(analytic)" : opt.input_name;
  rep.input_description = brdf.describe();
  rep.preset = preset.name;
  rep.preset_summary = preset.summary;
  rep.grid = preset.grid.describe();
  rep.precision = preset.precision == Precision::F16 ? "f16" : "f32";
  const DBasis& d0 = res.bases[0].d;
  const DBasis& g0 = res.bases[0].g;
  rep.rank = d0.rank;
  rep.rank_energy = d0.rank ? d0.energy_fraction : 1.0;
  rep.rank_residual = d0.rank ? d0.max_residual : 0.0;
  rep.g_rank = g0.rank;
  rep.g_rank_residual = g0.rank ? g0.max_residual : 0.0;
  rep.lobes = int(res.model.lobes());
  rep.lobe_ranks.clear();
  for (const auto& lb : res.bases) rep.lobe_ranks.push_back({lb.d.rank, lb.g.rank});
  rep.grid_nodes = data.samples.grid_nodes;
  rep.fitted_samples = data.samples.size();
  rep.geometry = data.samples.geometry;
  rep.threads = threads;
  rep.no_data_nodes = data.no_data;
  for (size_t b = 0; b < res.fits.size(); ++b) {
    const BandFit& f = res.fits[b];
    BandReport br;
    br.wavelength = data.wavelengths[b];
    br.E = f.E;
    br.E_rel = f.E_data > 0 ? f.E / f.E_data : 0.0;
    br.rho_bar = f.rho_bar;
    br.sweeps = f.sweeps;
    br.g_rejected = f.g_rejected;
    br.converged = f.converged;
    br.valid = f.valid;
    br.masked = data.masked[b];
    br.trace = f.trace;
    rep.values += data.masked[b];
    rep.bands.push_back(std::move(br));
  }
}

// The ratio's input size, like for like: the bytes of the file that hold the bands fitted.
void report_input_size(const FitOptions& opt, const Resampled& data, size_t nb, FitReport& rep) {
  if (!opt.input_file.empty()) {
    rep.input_kind = InputKind::File;
    rep.input_file_bytes = std::filesystem::file_size(opt.input_file);
    rep.input_bytes = measured_bytes(opt.input_file, nb);
  } else if (opt.input_bytes > 0) {
    rep.input_kind = InputKind::Given;
    rep.input_bytes = rep.input_file_bytes = opt.input_bytes;
  } else {
    rep.input_kind = InputKind::Resampled;
    rep.input_bytes = rep.input_file_bytes = uint64_t(data.values.size()) * 4;
  }
}

// The largest valid value of each band in the data fitted (the bound's reference).
std::vector<float> data_maxima(const Resampled& data) {
  std::vector<float> mx(data.wavelengths.size(), 0.f);
  for (size_t b = 0; b < mx.size(); ++b) {
    const float* v = data.band(b);
    for (size_t j = 0; j < data.samples.size(); ++j)
      if (v[j] > mx[b]) mx[b] = v[j];  // NaN (masked) compares false
  }
  return mx;
}

// The file's clamp (BandTables::fr_max): kFitBoundFactor times each band's largest data value.
void clamp_to_data(FactoredModel& model, const std::vector<float>& data_max) {
  for (size_t b = 0; b < model.bands.size(); ++b)
    if (data_max[b] > 0) model.bands[b].fr_max = float(kFitBoundFactor * data_max[b]);
}

// The global bound of the model as fitted (no clamp yet), on the validation pairs and on a dense
// near-mirror grazing set, against the largest value of the data on the grid and wherever the
// reference was evaluated inside the fit's domain; then the file's clamp at kFitBoundFactor
// times it (a safety net for the extrapolation at grazing pairs that carry no weight in the
// fit: the report says how often it engaged), and the errors on the validation pairs, at every
// band of the input (`input_bands`; the fit holds those of `keep`, band_selection.h).
void check_and_measure(const Brdf& brdf, const FitOptions& opt, const ValidationSet& vs, std::vector<float> data_max,
                       const std::vector<float>& input_bands, const std::vector<size_t>& keep, FitResult& res) {
  FitReport& rep = res.report;
  const size_t nb = res.model.bands.size();
  SampledValues vs_ref;
  if (opt.validation_pairs > 0) {
    ValidationSet gs = grazing_mirror_pairs(std::max(4096, opt.validation_pairs / 2));
    vs_ref = sample_values(brdf, input_bands, vs);  // every band of the input, those the fit left out too
    std::vector<float> mv = reference_max(vs_ref, vs),
                       mg = reference_max(sample_values(brdf, res.model.wavelengths, gs), gs);
    for (size_t b = 0; b < nb; ++b) data_max[b] = std::max({data_max[b], mv[keep[b]], mg[b]});
    BoundCheck a = check_bound(*res.brdf, data_max, vs);
    BoundCheck g = check_bound(*res.brdf, data_max, gs);
    rep.bound = a.max_ratio >= g.max_ratio ? a : g;
    rep.bound.over = a.over + g.over;
    rep.bound_checked = true;
  }
  for (size_t b = 0; b < nb; ++b) rep.bands[b].data_max = data_max[b];
  clamp_to_data(res.model, data_max);
  res.brdf = std::make_shared<FactoredBrdf>(res.model);
  if (opt.validation_pairs > 0) {
    rep.validation_pairs = vs.size();
    rep.errors = brdf_errors(vs_ref, *res.brdf, input_bands, vs);
    for (size_t b = 0; b < nb; ++b) rep.bands[b].error = rep.errors.per_band[keep[b]];
  }
}

// One fit of the resampled data with the preset as it is: every band, the spectral bases, the
// tables as the file stores them, the model (its errors are measured by the caller).
struct Candidate {
  std::vector<BandFit> fits;
  std::vector<LobeBases> bases;
  FactoredModel model;
  double fit_seconds = 0, basis_seconds = 0;
};

// Σ E/E_data over the bands.
double relative_error(const std::vector<BandFit>& fits) {
  double e = 0;
  for (const auto& f : fits) e += f.E_data > 0 ? f.E / f.E_data : 0.0;
  return e;
}

// Every band fitted again from its own tables (fitter.h, fit_bands' init: its lobes back-fitted
// once more and swept), `passes` times at most, each band keeping the better of its two fits,
// until a pass lowers the bands' summed relative error by less than 10⁻³ of itself. A band's fit
// from a cold start stops in a worse minimum than one warm-started along a chain of neighbours
// (on a 195-band plastic the chain's first band read E/E_data 0.0173, its last 0.0139), so a fit
// of a few bands chosen from many (band_selection.h) spends on these passes what the bands left
// out would have cost.
void refine_fits(const Resampled& data, const FitterOptions& fo, int passes, std::vector<BandFit>& fits) {
  for (int pass = 0; pass < passes; ++pass) {
    const double before = relative_error(fits);
    const LobeTables init = lobe_tables(fits);
    std::vector<BandFit> again = fit_bands(data, fo, &init);
    for (size_t b = 0; b < fits.size(); ++b) {
      if (!(again[b].E < fits[b].E)) continue;
      continue_fit(fits[b], again[b]);
      fits[b] = std::move(again[b]);
    }
    if (!(before - relative_error(fits) > 1e-3 * before)) break;
  }
}

Candidate fit_candidate(const Brdf& brdf, const Resampled& data, const Preset& preset, const FitOptions& opt) {
  Candidate c;
  auto tf = Clock::now();
  c.fits = fit_bands(data, preset.fitter);
  if (preset.refine_passes > 0) {
    // A few bands of many: every band cold as well as along the chains, each route refined, and
    // the one of the lower summed relative error kept (the fit is not convex: on the 195-band
    // stand-ins each route was up to 9 % worse than the other on one material).
    refine_fits(data, preset.fitter, preset.refine_passes, c.fits);
    FitterOptions cold = preset.fitter;
    cold.chains = int(data.wavelengths.size());
    std::vector<BandFit> other = fit_bands(data, cold);
    refine_fits(data, cold, preset.refine_passes, other);
    if (relative_error(other) < relative_error(c.fits)) c.fits = std::move(other);
  }
  c.fit_seconds = since(tf);
  auto tb = Clock::now();
  LobeTables tables = lobe_tables(c.fits);
  c.bases = fit_spectral_bases(data, preset, tables, c.fits);
  if (preset.precision == Precision::F16) quantise_tables(tables, c.bases);
  c.basis_seconds = since(tb);
  c.model = assemble_model(brdf, data, preset, opt, tables);
  return c;
}

// Fits 1, 2, ... lobes (at most preset.fitter.lobes), stopping at the first count that does not
// pay, and keeps the one whose log-RMSE (pooled over bands) on the selection pairs (metrics.h:
// selection_seed) is lowest, each model clamped at
// kFitBoundFactor times its data's largest grid value as the file's will be. A fit with more
// lobes is kept only if it is at least kLobeGain (presets.h) better than the best with fewer: a lobe costs
// a fifth to a half of the lobes' bytes and one more table lookup per evaluation, which a gain
// of a few per cent does not pay for (MERL stand-ins at `tiny`: a second lobe bought 1.5-2.4 %
// on the gold, copper and dielectric ones, and made tiny's file larger than default's; 23 % on
// the rough plastic).
// On data of more bands than kSelectionBands the counts are compared on that many bands spread
// over the range (the lobes a material needs are a property of its shape, which its bands
// share), and the count kept is then fitted on every band: on a 195-band isotropic RGL file the
// selection on every band took 7.6 s against 3.1 s for three lobes alone.
constexpr int kSelectionPairs = 8192;
constexpr int kMaxRefinePasses = 3;
constexpr size_t kSelectionBands = 12;

// The bands the data need (band_selection.h), of an input with bands of its own (a measured
// file; an analytic model is fitted at the wavelengths asked for): `data` left with those alone,
// and the preset's fit given what the bands left out would have cost: passes again
// (refine_fits), and warm-start chains of their share of the bands (a chain's first band is
// fitted cold, and ends in a worse minimum than its warm-started neighbours). Returns the
// indices kept.
std::vector<size_t> keep_needed_bands(const Brdf& brdf, Preset& preset, Resampled& data, FitReport& rep) {
  auto t0 = Clock::now();
  const size_t nb = data.wavelengths.size();
  const std::vector<size_t> keep = select_fit_bands(data, brdf.bands().empty() ? 0.0 : preset.band_tol);
  const size_t kept = keep.size();
  if (kept < nb) {
    data = band_subset(std::move(data), keep);
    preset.refine_passes = std::min<int>(kMaxRefinePasses, int(nb / kept) - 1);
    preset.fitter.chains = std::max<int>(1, int((uint64_t(preset.fitter.chains) * kept + nb - 1) / nb));
  }
  rep.band_selection_seconds = since(t0);
  rep.input_bands = nb;
  rep.band_tol = preset.band_tol;
  return keep;
}

Candidate choose_lobes(const Brdf& brdf, const Resampled& data, const Preset& preset, const FitOptions& opt,
                       FitReport& rep) {
  const int most = preset.fitter.lobes;
  const size_t nb = data.wavelengths.size();
  Resampled subset;
  if (nb > kSelectionBands) {
    std::vector<size_t> keep;
    for (size_t i = 0; i < kSelectionBands; ++i) keep.push_back((i * (nb - 1) + (kSelectionBands - 1) / 2) / (kSelectionBands - 1));
    subset = band_subset(data, keep);
  }
  const Resampled& scored = nb > kSelectionBands ? subset : data;
  const ValidationSet sel = make_validation_set(brdf, kSelectionPairs, selection_seed(brdf));
  const SampledValues ref = sample_values(brdf, scored.wavelengths, sel);
  const std::vector<float> data_max = data_maxima(scored);
  Candidate best;
  double best_e = 0;
  rep.lobe_selection.clear();
  // One lobe gets the sweeps lobe 0 gets among several (its greedy fit, then each back-fitting
  // round), so that it is not scored, and kept, less converged than they are.
  auto with_lobes = [&](int k) {
    Preset p = preset;
    p.fitter.lobes = k;
    if (k == 1) p.fitter.max_sweeps += preset.fitter.lobe_rounds * preset.fitter.lobe_round_sweeps;
    return p;
  };
  for (int k = 1; k <= most; ++k) {
    Candidate c = fit_candidate(brdf, scored, with_lobes(k), opt);
    FactoredModel clamped = c.model;
    clamp_to_data(clamped, data_max);
    const double e = brdf_errors(ref, FactoredBrdf(clamped), scored.wavelengths, sel).overall.log_rmse;
    rep.lobe_selection.push_back(e);
    rep.fit_seconds += c.fit_seconds;
    rep.basis_seconds += c.basis_seconds;
    if (k > 1 && !(e < best_e * (1 - kLobeGain))) break;  // a lobe that does not pay: stop adding
    best = std::move(c);
    best_e = e;
  }
  rep.selection_pairs = sel.size();
  rep.selection_bands = scored.wavelengths.size();
  if (&scored == &data) return best;
  // The count kept, fitted on every band, is scored again on the subset's bands and pairs: a
  // fit of several lobes whose spectral bases hold them less well over all the bands than over
  // the subset's (a red plastic stand-in at `fine`: two lobes read 0.086 where one read 0.037)
  // gives way to one lobe fewer, until a count holds its own.
  const std::vector<float> full_max = data_maxima(data);
  for (int k = int(best.model.lobes());; --k) {
    Candidate c = fit_candidate(brdf, data, with_lobes(k), opt);
    rep.fit_seconds += c.fit_seconds;
    rep.basis_seconds += c.basis_seconds;
    if (k == 1) return c;
    FactoredModel clamped = c.model;
    clamp_to_data(clamped, full_max);
    const double e = brdf_errors(ref, FactoredBrdf(clamped), scored.wavelengths, sel).overall.log_rmse;
    if (e < rep.lobe_selection[size_t(k) - 2]) return c;
    rep.lobe_recheck.push_back(e);
  }
}

}  // namespace

FitResult fit_brdf(const Brdf& brdf, const FitOptions& opt) {
  auto t0 = Clock::now();
  double cpu0 = process_cpu_seconds();
  Preset preset = preset_for(opt);
  int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  if (!(opt.lambda_min <= opt.lambda_max)) fail("fit: lambda_min ", opt.lambda_min, " > lambda_max ", opt.lambda_max);
  FitResult res;
  FitReport& rep = res.report;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    choose_azimuth_axes(brdf, opt, preset, rep);
    choose_narrowing(brdf, opt, preset);
    Resampled data = resample_input(brdf, preset, opt);
    rep.resample_seconds = data.seconds;
    const std::vector<float> input_bands = data.wavelengths;  // the errors are measured at all of them
    const std::vector<size_t> keep = keep_needed_bands(brdf, preset, data, rep);
    Candidate c;
    if (preset.select_isotropic_lobes) {
      c = choose_lobes(brdf, data, preset, opt, rep);
    } else {
      c = fit_candidate(brdf, data, preset, opt);
      rep.fit_seconds = c.fit_seconds;
      rep.basis_seconds = c.basis_seconds;
    }
    res.fits = std::move(c.fits);
    res.bases = std::move(c.bases);
    res.model = std::move(c.model);
    res.precision = preset.precision;
    res.brdf = std::make_shared<FactoredBrdf>(res.model);
    report_fit(brdf, data, preset, opt, res, threads, rep);
    if (preset.residual.enabled()) fit_model_residual(data, preset, res);
    report_input_size(opt, data, input_bands.size(), rep);
    std::vector<float> data_max = data_maxima(data);
    auto tm = Clock::now();
    // The validation pairs, of the input alone (metrics.h); the local bound reads the samples.
    ValidationSet vs;
    if (opt.validation_pairs > 0) {
      vs = make_validation_set(brdf, opt.validation_pairs, validation_seed(brdf));
      rep.local_bound = check_local_bound(*res.brdf, data, vs);
    }
    data = Resampled{};  // release the samples before the error pass
    check_and_measure(brdf, opt, vs, std::move(data_max), input_bands, keep, res);
    rep.metrics_seconds = since(tm);
  });
  rep.total_seconds = since(t0);
  rep.cpu_seconds = process_cpu_seconds() - cpu0;
  rep.peak_rss_mb = peak_rss_mb();
  // Last, once every figure is in: the size of the file save_fit writes, its stored summary
  // (with its times) included.
  rep.output_bytes = fbrdf_size(res.model, res.precision, res.bases, rep.stored_summary());
  rep.ratio = rep.output_bytes ? double(rep.input_bytes) / double(rep.output_bytes) : 0.0;
  return res;
}

void save_fit(const FitResult& fit, const std::string& path) {
  write_fbrdf(path, fit.model, fit.precision, fit.bases, fit.report.stored_summary());
}

FitResult fit_to_target(const Brdf& brdf, FitOptions o, double target,
                        const std::function<void(const std::string&)>& log) {
  if (!(target > 0)) fail("--target-error ", target, ": expected an error > 0");
  if (o.validation_pairs <= 0) fail("--target-error needs validation pairs (--validation-pairs > 0)");
  std::string tried;
  for (const std::string& p : preset_ladder()) {
    o.preset = p;
    FitResult r = fit_brdf(brdf, o);
    const double e = r.report.errors.overall.nrmse;
    if (log)
      log(str("preset ", p, ": nrmse_cos ", e, e <= target ? " <= " : " > ", "target ", target, ", ",
              r.report.output_bytes, " bytes"));
    if (e <= target) return r;
    tried += str(tried.empty() ? "" : ", ", p, " ", e);
  }
  fail("--target-error ", target, ": no preset reaches it (nrmse_cos on the validation pairs: ", tried,
       "); nothing written");
}

void check_fit_output(const std::string& out) {
  const auto dir = std::filesystem::path(out).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir))
    fail(out, ": the output folder ", dir.string(), " does not exist");
}

BrdfPtr compressed_from_file(const std::string& path, const CompressOptions& o) {
  return fit_cached(path, o).brdf;
}

BrdfPtr load_fbrdf(const std::string& path) {
  FbrdfContents c = read_fbrdf(path);
  return std::make_shared<FactoredBrdf>(std::move(c.model));
}

std::string describe_fbrdf(const std::string& path) {
  FbrdfContents c = read_fbrdf(path);
  const FactoredModel& m = c.model;
  std::string s;
  s += str("format      facet compressed BRDF (.fbrdf), version ", c.version, "\n");
  s += str("file        ", path, " (", c.file_bytes, " bytes)\n");
  s += str("model       factored microfacet (rho_d", m.has_diffuse_shape() ? " Q Q" : "", " + ", m.lobes() > 1 ? "sum of lobes " : "",
           "rho_s D F G G / cos cos), ",
           m.kind == BandKind::Rgb ? "RGB" : "spectral", m.two_sided ? ", two-sided" : "",
           m.grid.g_phi.n > 1 ? str(", G of elevation x azimuth (", m.grid.g.n, " x ", m.grid.g_phi.n, ")")
                              : str(", G of elevation (", m.grid.g.n, ")"),
           "\n");
  s += str("bands       ", m.wavelengths.size(), " (", m.wavelengths.front(), " - ", m.wavelengths.back(), " nm)\n");
  s += str("grid        ", m.grid.describe(), "\n");
  const int f_rank = c.lobe_f_ranks.empty() ? 0 : c.lobe_f_ranks[0];
  s += str("precision   ", c.precision == Precision::F16 ? "f16" : "f32", ", D basis rank ", c.rank,
           c.rank ? "" : " (none)", ", G basis rank ", c.g_rank, c.g_rank ? "" : " (none)",
           c.version >= 8 ? str(", F basis rank ", f_rank, f_rank ? "" : " (none)") : std::string(),
           m.has_diffuse_shape() && c.version >= 8 ? str(", Q basis rank ", c.q_rank, c.q_rank ? "" : " (none)") : std::string(),
           "\n");
  if (m.lobes() > 1) {
    std::string r;
    for (size_t k = 0; k < c.lobe_ranks.size(); ++k) {
      r += str(r.empty() ? "" : ", ", c.lobe_ranks[k].first, "/", c.lobe_ranks[k].second);
      if (c.version >= 8) r += str("/", c.lobe_f_ranks[k]);
    }
    s += str("lobes       ", m.lobes(), " (D/G", c.version >= 8 ? "/F" : "", " basis ranks per lobe: ", r, ")\n");
  }
  if (m.has_diffuse_shape()) {
    // Q at a few elevations, band-averaged (Q(0) = 1 as the fit leaves it).
    std::string q;
    for (double deg : {0.0, 60.0, 75.0, 85.0}) {
      const Lerp l = m.grid.g.lerp(float(deg * kPiD / 180));
      double sum = 0;
      for (const auto& t : m.bands) sum += (1 - l.t) * t.Q[size_t(l.i0)] + l.t * t.Q[size_t(l.i1)];
      q += str(q.empty() ? "" : ", ", deg, " deg ", sum / double(m.bands.size()));
    }
    s += str("diffuse     rho_d Q(theta_i) Q(theta_o), Q (band mean): ", q, "\n");
  }
  if (!m.grid.narrowing.empty()) {
    // W at a few θd (the table's own nodes are in the grid line's range).
    std::string w;
    for (double deg : {0.0, 30.0, 60.0, 75.0, 85.0}) {
      const Lerp l = m.grid.theta_d.lerp(float(deg * kPiD / 180));
      w += str(w.empty() ? "" : ", ", deg, " deg ", m.grid.narrowing_at(l));
    }
    s += str("narrowing   D at tan(theta_h) / W(theta_d), W: ", w, "\n");
  }
  if (!m.residual.empty()) {
    // The table's extent and how far its factor reaches: the range of exp(r) over its nodes
    // and bands.
    const ResidualTable& r = m.residual;
    double lo = 0, hi = 0;
    for (size_t b = 0; b < m.bands.size(); ++b)
      for (size_t e = 0; e < r.size(); ++e) {
        double v = 0;
        for (int j = 0; j < r.rank; ++j) v += double(r.coeffs[b * size_t(r.rank) + size_t(j)]) * r.basis[size_t(j) * r.size() + e];
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    s += str("residual    x exp(r(theta_h', phi_h, theta_d, phi_d)) on ", r.theta_h.n, " x ", r.phi_h.n, " x ", r.theta_d.n,
             " x ", r.phi_d.n, " nodes, spectral rank ", r.rank, "; the factor over nodes and bands ",
             std::exp(std::max(lo, -double(kMaxLogResidual))), " to ", std::exp(std::min(hi, double(kMaxLogResidual))), "\n");
  }
  s += str("source      ", m.source, "\n");
  if (!c.summary.empty()) {
    try {
      auto j = nlohmann::json::parse(c.summary);
      if (j.contains("preset")) s += str("preset      ", j["preset"].get<std::string>(), "\n");
      if (j.contains("error_overall")) {
        const auto& e = j["error_overall"];
        s += str("fit error   nrmse ", e.value("nrmse_cos", 0.0), ", log-rmse ", e.value("log_rmse", 0.0),
                 ", rel p50 ", e.value("rel_p50", 0.0), " p90 ", e.value("rel_p90", 0.0), "\n");
      }
      if (j.contains("error_grazing")) {
        const auto& e = j["error_grazing"];
        s += str("  >80 deg   nrmse ", e.value("nrmse_cos", 0.0), ", log-rmse ", e.value("log_rmse", 0.0), "\n");
      }
    } catch (const std::exception&) {
      s += str("summary     (unreadable)\n");
    }
  }
  return s;
}

bool is_fbrdf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  return in.gcount() == 8 && std::memcmp(head, kFbrdfMagic, 8) == 0;
}

BrdfPtr load_material_file(const std::string& path, const LoadOptions& options) {
  if (is_fbrdf(path)) return load_fbrdf(path);
  if (is_corrected_fit(path)) return load_corrected_fit(path, options);
  return load_measured(path, options);
}

std::string describe_material_file(const std::string& path, const Brdf* loaded) {
  std::string d = is_fbrdf(path)            ? describe_fbrdf(path)
                  : is_corrected_fit(path) ? str("file        ", path, "\n", describe_corrected_fit(path), "\n")
                                           : describe_measured(path);
  // What rendering it costs in memory, beside the file's size (a corrected fit or a pack decodes
  // to tables over the file's incidences; a fit's bands are held in float).
  char mem[96];
  std::snprintf(mem, sizeof mem, "in memory   %.2f MB to render (tables, CDFs and lookup tables, every band)\n",
                double((loaded ? loaded->memory_bytes() : load_material_file(path)->memory_bytes())) / 1e6);
  return d + mem;
}

}  // namespace facet::compress
