// The compression facade: fit_brdf (resample → weights → fit → basis → errors → report), the
// content-hash fit cache, and the .fbrdf entry points (see compress.h).
#include "compress/compress.h"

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
#include "compress/half.h"
#include "compress/fit_cache.h"
#include "compress/metrics.h"
#include "compress/resample.h"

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

FitResult fit_brdf(const Brdf& brdf, const FitOptions& opt) {
  auto t0 = Clock::now();
  double cpu0 = process_cpu_seconds();
  Preset preset = make_preset(opt.preset);
  if (opt.grid) preset.grid = *opt.grid;
  if (opt.fitter) preset.fitter = *opt.fitter;
  if (opt.max_rank >= 0) preset.max_rank = opt.max_rank;
  if (opt.g_max_rank >= 0) preset.g_max_rank = opt.g_max_rank;
  if (opt.precision >= 0) preset.precision = Precision(opt.precision);
  preset.fitter.progress = opt.progress;
  int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  if (!(opt.lambda_min <= opt.lambda_max)) fail("fit: lambda_min ", opt.lambda_min, " > lambda_max ", opt.lambda_max);

  FitResult res;
  FitReport& rep = res.report;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    // Which bands.
    std::vector<float> lambdas;
    auto native = brdf.bands();
    bool use_native = false;
    if (!native.empty()) {
      if (brdf.band_kind() == BandKind::Spectral &&
          (opt.lambda_min > native.back() || opt.lambda_max < native.front()))
        fail(opt.input_name.empty() ? "fit" : opt.input_name, ": the wavelength range [", opt.lambda_min, ", ",
             opt.lambda_max, "] nm lies outside the data's bands (", native.front(), " - ", native.back(), " nm)");
      lambdas = brdf.band_kind() == BandKind::Rgb ? std::vector<float>(native.begin(), native.end())
                                                  : select_bands(native, opt.lambda_min, opt.lambda_max);
      use_native = lambdas.size() == native.size();
    } else if (!opt.wavelengths.empty()) {
      lambdas = opt.wavelengths;
    } else {
      lambdas = {550.f};
    }
    // Checks the model would make only after the fit, made before it.
    validate_bands(use_native ? brdf.band_kind() : BandKind::Spectral, lambdas,
                   opt.input_name.empty() ? "fit" : opt.input_name);
    Resampled data = resample(brdf, preset.grid, use_native ? std::span<const float>() : std::span<const float>(lambdas),
                              opt.progress);
    if (use_native) data.kind = brdf.band_kind();
    if (std::none_of(data.values.begin(), data.values.end(), [](float v) { return !std::isnan(v); }))
      fail(opt.input_name.empty() ? "fit" : opt.input_name, ": no valid data to fit: every value on the fit grid is ",
           data.no_data == data.samples.size() ? "a no-data cell" : "masked (no data, NaN, Inf, negative or huge)");
    rep.resample_seconds = data.seconds;
    auto tf = Clock::now();
    std::vector<BandFit> fits = fit_bands(data, preset.fitter);
    rep.fit_seconds = since(tf);
    size_t nb = fits.size();
    std::vector<BandTables> tables(nb);
    for (size_t b = 0; b < nb; ++b) tables[b] = fits[b].tables;
    // A re-fit after a basis projection, with D (and G) frozen at the projected tables; one
    // trace per band: the re-fit's clock continues where the first fit's ended.
    auto refit = [&](bool freeze_g) {
      FitterOptions fo = preset.fitter;
      fo.freeze_d = true;
      fo.freeze_g = freeze_g;
      fo.warm_start = false;
      fo.max_sweeps = preset.refit_sweeps;
      std::vector<BandFit> refits = fit_bands(data, fo, &tables);
      for (size_t b = 0; b < nb; ++b) {
        double t_end = fits[b].trace.empty() ? 0.0 : fits[b].trace.back().seconds;
        for (auto& p : refits[b].trace) p.seconds += t_end;
        refits[b].trace.insert(refits[b].trace.begin(), fits[b].trace.begin(), fits[b].trace.end());
        refits[b].tables.D = tables[b].D;
        if (freeze_g) refits[b].tables.G = tables[b].G;
        tables[b] = refits[b].tables;
        refits[b].sweeps += fits[b].sweeps;
        fits[b] = std::move(refits[b]);
      }
    };
    // Spectral basis for D, then the other blocks re-fitted with D frozen.
    auto tb = Clock::now();
    if (preset.max_rank > 0 && nb > 1) {
      res.basis = fit_d_basis(tables, preset.max_rank, preset.rank_tol, preset.precision == Precision::F16);
      for (size_t b = 0; b < nb; ++b) tables[b].D = reconstruct_d(res.basis, b);
      if (preset.refit_after_basis) refit(false);
    }
    // Spectral basis for G (a G of elevation and azimuth), rebuilt in the fit's shape, then F,
    // ρs, ρd re-fitted with D and G frozen.
    if (preset.g_max_rank > 0 && nb > 1 && preset.grid.g_phi.n > 1) {
      std::vector<std::vector<float>> gs;
      for (const auto& t : tables) gs.push_back(t.G);
      res.g_basis = fit_table_basis(gs, preset.g_max_rank, preset.g_rank_tol, preset.precision == Precision::F16);
      for (size_t b = 0; b < nb; ++b) {
        tables[b].G = reconstruct_d(res.g_basis, b);
        project_g_shape(tables[b].G, preset.grid);
      }
      refit(true);
    }
    res.precision = preset.precision;
    if (preset.precision == Precision::F16)
      for (auto& t : tables) {
        quantise_half(t.F);
        if (res.g_basis.rank == 0) quantise_half(t.G);
        if (res.basis.rank == 0) quantise_half(t.D);
      }
    rep.basis_seconds = since(tb);
    res.model.grid = preset.grid;
    res.model.wavelengths = data.wavelengths;
    res.model.kind = data.kind;
    res.model.two_sided = brdf.two_sided();
    res.model.bands = std::move(tables);
    res.model.source = opt.input_name.empty() ? brdf.describe() : opt.input_name;
    res.brdf = std::make_shared<FactoredBrdf>(res.model);

    // Report.
    rep.input = opt.input_name.empty() ? "(analytic)" : opt.input_name;
    rep.input_description = brdf.describe();
    rep.preset = preset.name;
    rep.preset_summary = preset.summary;
    rep.grid = preset.grid.describe();
    rep.precision = preset.precision == Precision::F16 ? "f16" : "f32";
    rep.rank = res.basis.rank;
    rep.rank_energy = res.basis.rank ? res.basis.energy_fraction : 1.0;
    rep.rank_residual = res.basis.rank ? res.basis.max_residual : 0.0;
    rep.g_rank = res.g_basis.rank;
    rep.g_rank_residual = res.g_basis.rank ? res.g_basis.max_residual : 0.0;
    rep.grid_nodes = data.samples.grid_nodes;
    rep.fitted_samples = data.samples.size();
    rep.geometry = data.samples.geometry;
    rep.threads = threads;
    // The largest valid value of each band in the data fitted (the bound's reference).
    std::vector<float> data_max(nb, 0.f);
    for (size_t b = 0; b < nb; ++b) {
      const float* v = data.band(b);
      for (size_t j = 0; j < data.samples.size(); ++j)
        if (v[j] > data_max[b]) data_max[b] = v[j];  // NaN (masked) compares false
    }
    rep.no_data_nodes = data.no_data;
    for (size_t b = 0; b < nb; ++b) {
      BandReport br;
      br.data_max = data_max[b];
      br.wavelength = data.wavelengths[b];
      br.E = fits[b].E;
      br.E_rel = fits[b].E_data > 0 ? fits[b].E / fits[b].E_data : 0.0;
      br.rho_bar = fits[b].rho_bar;
      br.sweeps = fits[b].sweeps;
      br.g_rejected = fits[b].g_rejected;
      br.converged = fits[b].converged;
      br.valid = fits[b].valid;
      br.masked = data.masked[b];
      br.trace = fits[b].trace;
      rep.values += data.masked[b];
      rep.bands.push_back(std::move(br));
    }
    if (!opt.input_file.empty()) {
      // Like for like: the bytes of the file that hold the bands fitted.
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
    res.fits = std::move(fits);
    auto tm = Clock::now();
    ValidationSet vs, gs;
    if (opt.validation_pairs > 0) {  // pairs of the input alone (metrics.h); the local bound reads the samples
      vs = make_validation_set(brdf, opt.validation_pairs, validation_seed(brdf));
      rep.local_bound = check_local_bound(*res.brdf, data, vs);
    }
    data = Resampled{};  // release the samples before the error pass
    SampledValues vs_ref;
    if (opt.validation_pairs > 0) {
      // The bound of the model as fitted (no clamp yet), on the validation pairs and on a dense
      // near-mirror grazing set, against the largest value of the data on the grid and wherever
      // the reference was evaluated inside the fit's domain.
      gs = grazing_mirror_pairs(std::max(4096, opt.validation_pairs / 2));
      vs_ref = sample_values(brdf, res.model.wavelengths, vs);
      std::vector<float> mv = reference_max(vs_ref, vs),
                         mg = reference_max(sample_values(brdf, res.model.wavelengths, gs), gs);
      for (size_t b = 0; b < nb; ++b) data_max[b] = std::max({data_max[b], mv[b], mg[b]});
      BoundCheck a = check_bound(*res.brdf, data_max, vs);
      BoundCheck g = check_bound(*res.brdf, data_max, gs);
      rep.bound = a.max_ratio >= g.max_ratio ? a : g;
      rep.bound.over = a.over + g.over;
      rep.bound_checked = true;
    }
    // The file clamps the model at the bound: a safety net for the extrapolation at grazing
    // pairs that carry no weight in the fit (the report says how often it engaged above).
    for (size_t b = 0; b < nb; ++b) {
      rep.bands[b].data_max = data_max[b];
      if (data_max[b] > 0) res.model.bands[b].fr_max = float(kFitBoundFactor * data_max[b]);
    }
    res.brdf = std::make_shared<FactoredBrdf>(res.model);
    if (opt.validation_pairs > 0) {
      rep.validation_pairs = vs.size();
      rep.errors = brdf_errors(vs_ref, *res.brdf, res.model.wavelengths, vs);
      for (size_t b = 0; b < nb; ++b) rep.bands[b].error = rep.errors.per_band[b];
    }
    rep.metrics_seconds = since(tm);
  });
  rep.output_bytes = fbrdf_size(res.model, res.precision, &res.basis, rep.stored_summary(), &res.g_basis);
  rep.ratio = rep.output_bytes ? double(rep.input_bytes) / double(rep.output_bytes) : 0.0;
  rep.total_seconds = since(t0);
  rep.cpu_seconds = process_cpu_seconds() - cpu0;
  rep.peak_rss_mb = peak_rss_mb();
  return res;
}

void save_fit(const FitResult& fit, const std::string& path) {
  write_fbrdf(path, fit.model, fit.precision, &fit.basis, fit.report.stored_summary(), &fit.g_basis);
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
  s += str("model       factored microfacet (rho_d + rho_s D F G G / cos cos), ",
           m.kind == BandKind::Rgb ? "RGB" : "spectral", m.two_sided ? ", two-sided" : "",
           m.grid.g_phi.n > 1 ? str(", G of elevation x azimuth (", m.grid.g.n, " x ", m.grid.g_phi.n, ")")
                              : str(", G of elevation (", m.grid.g.n, ")"),
           "\n");
  s += str("bands       ", m.wavelengths.size(), " (", m.wavelengths.front(), " - ", m.wavelengths.back(), " nm)\n");
  s += str("grid        ", m.grid.describe(), "\n");
  s += str("precision   ", c.precision == Precision::F16 ? "f16" : "f32", ", D basis rank ", c.rank,
           c.rank ? "" : " (none)", ", G basis rank ", c.g_rank, c.g_rank ? "" : " (none)", "\n");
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

}  // namespace facet::compress
