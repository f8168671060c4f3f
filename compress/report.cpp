// Fit reports (see report.h).
#include "compress/report.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "brdf/vec.h"
#include "compress/symmetry.h"

namespace facet::compress {

double peak_rss_mb() {
  struct rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

double process_cpu_seconds() {
  struct rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * u.ru_utime.tv_usec + double(u.ru_stime.tv_sec) + 1e-6 * u.ru_stime.tv_usec;
}

nlohmann::json to_json(const ErrorStats& e) {
  return {{"rmse_cos", e.rmse}, {"nrmse_cos", e.nrmse}, {"log_rmse", e.log_rmse},
          {"rel_p50", e.rel_p50}, {"rel_p90", e.rel_p90}, {"rel_p99", e.rel_p99}, {"count", e.count}};
}

nlohmann::json to_json(const MaskCounts& m) {
  return {{"below_horizon", m.below_horizon}, {"grazing", m.grazing}, {"no_data", m.no_data}, {"nan", m.nan},
          {"inf", m.inf}, {"negative", m.negative}, {"huge", m.huge}};
}

nlohmann::json FitReport::to_json(bool with_traces) const {
  using nlohmann::json;
  json j;
  j["input"] = input;
  j["input_description"] = input_description;
  j["preset"] = preset;
  j["preset_summary"] = preset_summary;
  j["grid"] = grid;
  j["precision"] = precision;
  j["basis_rank"] = rank;
  j["basis_energy_fraction"] = rank_energy;
  j["basis_max_band_residual"] = rank_residual;
  j["g_basis_rank"] = g_rank;
  j["g_basis_max_band_residual"] = g_rank_residual;
  j["lobes"] = lobes;
  if (!lobe_selection.empty())
    j["lobe_selection"] = {{"log_rmse_by_lobes", lobe_selection}, {"pairs", selection_pairs},
                           {"bands", selection_bands}, {"chosen", lobes}, {"refused_on_every_band", lobe_recheck}};
  if (!residual.empty()) {
    j["residual"] = {{"table", residual},
                     {"seconds", residual_seconds},
                     {"log_misfit_before", residual_e_before},
                     {"log_misfit_after", residual_e_after},
                     {"basis_max_band_residual", residual_basis_residual}};
  }
  if (half_turn_asymmetry >= 0) {
    j["rotation_asymmetry"] = rotation_asymmetry;
    j["half_turn_asymmetry"] = half_turn_asymmetry;
    j["d_azimuth_period"] = d_azimuth_period;
  }
  j["lobe_basis_ranks"] = nlohmann::json::array();
  for (const auto& [d, g] : lobe_ranks) j["lobe_basis_ranks"].push_back({{"D", d}, {"G", g}});
  j["input_bytes"] = input_bytes;
  j["input_bytes_means"] = input_kind_text();
  j["input_file_bytes"] = input_file_bytes;
  j["output_bytes"] = output_bytes;
  j["compression_ratio"] = ratio;
  j["bands"] = bands.size();
  j["input_bands"] = input_bands;
  j["band_tol"] = band_tol;
  j["grid_nodes"] = grid_nodes;
  j["fitted_samples"] = fitted_samples;
  j["masked_nodes"] = compress::to_json(geometry);
  j["masked_values"] = compress::to_json(values);
  j["no_data_nodes"] = no_data_nodes;
  if (bound_checked) j["bound"] = bound_json();
  if (bound_checked) j["local_bound"] = local_bound_json();
  j["seconds"] = {{"resample", resample_seconds}, {"band_selection", band_selection_seconds}, {"fit", fit_seconds}, {"basis", basis_seconds},
                  {"metrics", metrics_seconds}, {"total", total_seconds}, {"cpu", cpu_seconds}};
  j["peak_rss_mb"] = peak_rss_mb;
  j["threads"] = threads;
  j["validation_pairs"] = validation_pairs;
  j["error"] = {{"overall", compress::to_json(errors.overall)},
                {"peak", compress::to_json(errors.peak)},
                {"grazing_above_80deg", compress::to_json(errors.grazing)},
                {"rest", compress::to_json(errors.rest)},
                {"skipped_unusable_reference", errors.skipped},
                {"skipped_no_data_pairs", errors.no_data}};
  json jb = json::array();
  for (const auto& b : bands) {
    json e = {{"wavelength", b.wavelength}, {"E", b.E}, {"E_rel", b.E_rel}, {"rho_bar", b.rho_bar},
              {"sweeps", b.sweeps}, {"converged", b.converged}, {"g_steps_rejected", b.g_rejected},
              {"valid_samples", b.valid}, {"data_max", b.data_max}, {"masked", compress::to_json(b.masked)},
              {"error", compress::to_json(b.error)}};
    if (with_traces) {
      json t = json::array();
      for (const auto& p : b.trace) t.push_back({p.seconds, p.E});
      e["E_trace_seconds_E"] = t;
    }
    jb.push_back(e);
  }
  j["per_band"] = jb;
  return j;
}

FitSummary FitReport::summary() const {
  FitSummary s;
  s.input = input;
  s.input_description = input_description;
  s.preset = preset;
  s.grid = grid;
  s.precision = precision;
  s.bands = bands.size();
  s.basis_rank = rank;
  s.lobes = lobes;
  s.input_bytes = input_bytes;
  s.input_file_bytes = input_file_bytes;
  s.output_bytes = output_bytes;
  s.no_data_nodes = no_data_nodes;
  s.ratio = ratio;
  s.total_seconds = total_seconds;
  s.peak_rss_mb = peak_rss_mb;
  s.overall = errors.overall;
  s.peak = errors.peak;
  s.grazing = errors.grazing;
  s.rest = errors.rest;
  s.bound_checked = bound_checked;
  if (bound_checked) {
    s.bound_ok = bound.ok();
    s.bound_max_ratio = bound.max_ratio;
    s.bound_limit = kFitBoundFactor;
  }
  return s;
}

nlohmann::json FitSummary::to_json() const {
  nlohmann::json j = {{"input", input}, {"input_description", input_description}, {"preset", preset},
                      {"grid", grid}, {"precision", precision}, {"bands", bands}, {"basis_rank", basis_rank},
                      {"lobes", lobes}, {"input_bytes", input_bytes}, {"input_file_bytes", input_file_bytes},
                      {"output_bytes", output_bytes}, {"no_data_nodes", no_data_nodes},
                      {"compression_ratio", ratio}, {"seconds", {{"total", total_seconds}}},
                      {"peak_rss_mb", peak_rss_mb},
                      {"error", {{"overall", compress::to_json(overall)}, {"peak", compress::to_json(peak)},
                                 {"grazing_above_80deg", compress::to_json(grazing)},
                                 {"rest", compress::to_json(rest)}}}};
  if (bound_checked)
    j["bound"] = {{"max_model_over_data_max", bound_max_ratio}, {"limit", bound_limit}, {"ok", bound_ok}};
  return j;
}

namespace {

/// The value at a dotted key ("error.overall.nrmse_cos") of a stored report, of the JSON type
/// `want` names; fails naming the file, the key, what was expected and what was found.
const nlohmann::json& report_key(const nlohmann::json& j, const std::string& key, const char* want,
                                 const std::string& where) {
  const nlohmann::json* v = &j;
  size_t from = 0;
  while (true) {
    const size_t dot = key.find('.', from);
    const std::string part = key.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!v->is_object())
      fail(where, ": fit report key '", key, "': expected an object holding '", part, "', found ", v->type_name());
    auto it = v->find(part);
    if (it == v->end()) fail(where, ": fit report has no key '", key, "' (expected ", want, ")");
    v = &*it;
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  const std::string w = want;
  const bool ok = w == "a number" ? v->is_number()
                  : w == "a whole number" ? v->is_number_unsigned() || (v->is_number_integer() && v->get<int64_t>() >= 0)
                  : w == "a string"       ? v->is_string()
                  : w == "true or false"  ? v->is_boolean()
                                          : v->is_object();
  if (!ok) fail(where, ": fit report key '", key, "': expected ", want, ", found ", v->type_name(), " ", v->dump().substr(0, 40));
  return *v;
}

ErrorStats error_from_json(const nlohmann::json& j, const std::string& key, const std::string& where) {
  auto n = [&](const char* k) { return report_key(j, key + "." + k, "a number", where).get<double>(); };
  ErrorStats e;
  e.rmse = n("rmse_cos");
  e.nrmse = n("nrmse_cos");
  e.log_rmse = n("log_rmse");
  e.rel_p50 = n("rel_p50");
  e.rel_p90 = n("rel_p90");
  e.rel_p99 = n("rel_p99");
  e.count = report_key(j, key + ".count", "a whole number", where).get<uint64_t>();
  return e;
}

}  // namespace

FitSummary FitSummary::from_json(const nlohmann::json& j, const std::string& where) {
  auto text = [&](const char* k) { return report_key(j, k, "a string", where).get<std::string>(); };
  auto whole = [&](const char* k) { return report_key(j, k, "a whole number", where).get<uint64_t>(); };
  auto number = [&](const char* k) { return report_key(j, k, "a number", where).get<double>(); };
  if (!j.is_object()) fail(where, ": expected a fit report (a JSON object), found ", j.type_name());
  FitSummary s;
  s.input = text("input");
  s.input_description = text("input_description");
  s.preset = text("preset");
  s.grid = text("grid");
  s.precision = text("precision");
  s.bands = whole("bands");
  s.basis_rank = int(whole("basis_rank"));
  s.lobes = int(whole("lobes"));
  s.input_bytes = whole("input_bytes");
  s.input_file_bytes = whole("input_file_bytes");
  s.output_bytes = whole("output_bytes");
  s.no_data_nodes = whole("no_data_nodes");
  s.ratio = number("compression_ratio");
  s.total_seconds = number("seconds.total");
  s.peak_rss_mb = number("peak_rss_mb");
  s.overall = error_from_json(j, "error.overall", where);
  s.peak = error_from_json(j, "error.peak", where);
  s.grazing = error_from_json(j, "error.grazing_above_80deg", where);
  s.rest = error_from_json(j, "error.rest", where);
  s.bound_checked = j.contains("bound");
  if (s.bound_checked) {
    s.bound_max_ratio = number("bound.max_model_over_data_max");
    s.bound_limit = number("bound.limit");
    s.bound_ok = report_key(j, "bound.ok", "true or false", where).get<bool>();
  }
  return s;
}

std::string FitReport::stored_summary() const {
  nlohmann::json j = {{"input", input_description}, {"preset", preset}, {"bands", bands.size()}, {"lobes", lobes},
                      {"error_overall", compress::to_json(errors.overall)},
                      {"error_peak", compress::to_json(errors.peak)},
                      {"error_grazing", compress::to_json(errors.grazing)},
                      {"error_rest", compress::to_json(errors.rest)},
                      {"input_bytes", input_bytes}, {"input_bytes_means", input_kind_text()},
                      {"fit_seconds", fit_seconds + resample_seconds + basis_seconds}};
  if (bound_checked) j["bound"] = bound_json();
  return j.dump();
}

std::string FitReport::text() const {
  char buf[512];
  std::string s;
  auto line = [&](const char* fmt, auto... a) {
    std::snprintf(buf, sizeof buf, fmt, a...);
    s += buf;
    s += "\n";
  };
  line("input       %s (%s)", input.c_str(), input_description.c_str());
  line("preset      %s", preset_summary.c_str());
  line("grid        %s", grid.c_str());
  line("bands       %zu, precision %s, D basis rank %d (energy %.8f, worst band residual %.2g), G basis rank %d "
       "(worst band residual %.2g)",
       bands.size(), precision.c_str(), rank, rank_energy, rank_residual, g_rank, g_rank_residual);
  if (half_turn_asymmetry >= 0)
    line("symmetry    asymmetry under rotations %.3g (isotropic below %.2g), under a half turn %.3g (below %.2g): %s",
         rotation_asymmetry, kIsotropyTolerance, half_turn_asymmetry, kHalfTurnTolerance,
         rotation_asymmetry <= kIsotropyTolerance ? "isotropic, no azimuth in D and G"
         : d_azimuth_period > 4                   ? "D and G azimuth period 2 pi (no half-turn symmetry)"
                                                  : "D and G azimuth period pi");
  if (lobes > 1) {
    std::string r;
    for (const auto& [d, g] : lobe_ranks) r += str(r.empty() ? "" : ", ", d, "/", g);
    line("lobes       %d (D/G basis ranks per lobe: %s)", lobes, r.c_str());
  }
  if (!lobe_selection.empty()) {
    std::string r;
    for (size_t k = 0; k < lobe_selection.size(); ++k) {
      char v[32];
      std::snprintf(v, sizeof v, "%.4g", lobe_selection[k]);
      r += str(k ? ", " : "", k + 1, ": ", v);
    }
    line("selection   %d lobe%s, by log-rmse on %llu selection pairs%s (%s)", lobes, lobes > 1 ? "s" : "",
         (unsigned long long)selection_pairs,
         selection_bands < bands.size() ? str(" and ", selection_bands, " of the bands").c_str() : "", r.c_str());
    for (size_t i = 0; i < lobe_recheck.size(); ++i)
      line("            %d lobes refused: fitted on every band, log-rmse %.4g on those pairs and bands",
           lobes + int(lobe_recheck.size() - i), lobe_recheck[i]);
  }
  if (!residual.empty())
    line("residual    %s: weighted log misfit on the grid %.4g -> %.4g (basis: worst band residual %.2g), %.1f s",
         residual.c_str(), residual_e_before, residual_e_after, residual_basis_residual, residual_seconds);
  line("size        %llu bytes -> ratio %.1fx against %llu input bytes: %s", (unsigned long long)output_bytes,
       ratio, (unsigned long long)input_bytes, input_kind_text().c_str());
  if (input_file_bytes != input_bytes)
    line("            (the whole input file is %llu bytes: ratio %.1fx)", (unsigned long long)input_file_bytes,
         output_bytes ? double(input_file_bytes) / double(output_bytes) : 0.0);
  if (input_bands > bands.size())
    line("bands       %zu of the input's %llu fitted (each band left out within %.3g of linear interpolation between "
         "its kept neighbours; the errors below at all %llu), %.2f s",
         bands.size(), (unsigned long long)input_bands, band_tol, (unsigned long long)input_bands, band_selection_seconds);
  line("samples     %llu grid nodes, %llu fitted; masked nodes: %llu below horizon, %llu grazing, %llu no data",
       (unsigned long long)grid_nodes, (unsigned long long)fitted_samples,
       (unsigned long long)geometry.below_horizon, (unsigned long long)geometry.grazing,
       (unsigned long long)no_data_nodes);
  line("masked vals %llu NaN, %llu Inf, %llu negative, %llu huge (all bands)",
       (unsigned long long)values.nan, (unsigned long long)values.inf,
       (unsigned long long)values.negative, (unsigned long long)values.huge);
  auto err = [&](const char* name, const ErrorStats& e) {
    line("%-11s nrmse %.4g  rmse %.4g  log-rmse %.4g  rel p50 %.4g p90 %.4g p99 %.4g  (%llu)", name,
         e.nrmse, e.rmse, e.log_rmse, e.rel_p50, e.rel_p90, e.rel_p99, (unsigned long long)e.count);
  };
  err("error", errors.overall);
  err(" peak", errors.peak);
  err(" >80 deg", errors.grazing);
  err(" rest", errors.rest);
  if (errors.no_data) line("            (%llu validation pairs fall on no-data cells: skipped)", (unsigned long long)errors.no_data);
  if (bound_checked) {
    const double deg = 180.0 / kPiD;
    line("bound       model / band's data max: at most %.3g (band %d, theta_i %.1f, theta_o %.1f deg); limit %.3g: %s",
         bound.max_ratio, bound.band, std::acos(std::clamp(double(bound.wi.z), -1.0, 1.0)) * deg,
         std::acos(std::clamp(double(bound.wo.z), -1.0, 1.0)) * deg, kFitBoundFactor,
         bound.ok() ? "ok"
                    : str("EXCEEDED at ", bound.over, " (pair, band) values; the file clamps the model there").c_str());
  }
  if (bound_checked) {
    const LocalBoundCheck& lb = local_bound;
    const double deg = 180.0 / kPiD;
    line("local bound model / (data's max at the cell's nodes + floor): at most %.3g (band %d, theta_i %.1f, "
         "theta_o %.1f deg: %.4g over %.4g + %.3g); limit %.3g: %s",
         lb.max_ratio, lb.band, std::acos(std::clamp(double(lb.wi.z), -1.0, 1.0)) * deg,
         std::acos(std::clamp(double(lb.wo.z), -1.0, 1.0)) * deg, double(lb.model), double(lb.local_max),
         double(lb.floor), kLocalBoundFactor,
         lb.ok() ? "ok" : str("EXCEEDED at ", lb.over, " of ", lb.checked, " (pair, band) values checked (reported, not clamped)").c_str());
  }
  int sweeps = 0, conv = 0;
  for (const auto& b : bands) {
    sweeps += b.sweeps;
    conv += b.converged;
  }
  line("sweeps      %.1f per band on average, %d/%zu bands converged", bands.empty() ? 0.0 : double(sweeps) / bands.size(),
       conv, bands.size());
  line("time        resample %.2fs, fit %.2fs, basis %.2fs, metrics %.2fs, total %.2fs wall, %.2fs CPU (%d threads)",
       resample_seconds, fit_seconds, basis_seconds, metrics_seconds, total_seconds, cpu_seconds, threads);
  line("memory      peak %.0f MB", peak_rss_mb);
  return s;
}

std::string FitReport::input_kind_text() const {
  switch (input_kind) {
    case InputKind::File:
      return str("the input file's bytes that hold the ", std::max<uint64_t>(input_bands, bands.size()), " bands fitted");
    case InputKind::Given: return "the size given for the input";
    default: return "the resampled data (analytic input)";
  }
}

nlohmann::json FitReport::bound_json() const {
  return {{"max_model_over_data_max", bound.max_ratio}, {"band", bound.band}, {"limit", kFitBoundFactor},
          {"values_over_limit", bound.over}, {"ok", bound.ok()},
          {"theta_i_deg", std::acos(std::clamp(double(bound.wi.z), -1.0, 1.0)) * 180.0 / kPiD},
          {"theta_o_deg", std::acos(std::clamp(double(bound.wo.z), -1.0, 1.0)) * 180.0 / kPiD}};
}

nlohmann::json FitReport::local_bound_json() const {
  const LocalBoundCheck& lb = local_bound;
  auto dir = [](const Vec3& w) { return nlohmann::json::array({w.x, w.y, w.z}); };
  return {{"max_ratio", lb.max_ratio}, {"band", lb.band}, {"limit", kLocalBoundFactor},
          {"floor_fraction_of_mean", kLocalBoundFloor}, {"over", lb.over}, {"checked", lb.checked},
          {"ok", lb.ok()}, {"model", lb.model}, {"local_max", lb.local_max}, {"floor", lb.floor},
          {"wi", dir(lb.wi)}, {"wo", dir(lb.wo)},
          {"theta_i_deg", std::acos(std::clamp(double(lb.wi.z), -1.0, 1.0)) * 180.0 / kPiD},
          {"theta_o_deg", std::acos(std::clamp(double(lb.wo.z), -1.0, 1.0)) * 180.0 / kPiD}};
}

void FitReport::write(const std::string& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail(dir, ": cannot create report directory (", ec.message(), ")");
  auto put = [&](const std::string& name, const std::string& content) {
    write_text_file_atomic(dir + "/" + name, content);
  };
  put("fit_report.json", to_json(true).dump(2) + "\n");
  std::string csv =
      "band,wavelength_nm,E,E_rel,sweeps,converged,valid_samples,masked_nan,masked_inf,masked_negative,"
      "masked_huge,nrmse_cos,rmse_cos,log_rmse,rel_p50,rel_p90,rel_p99\n";
  char buf[512];
  for (size_t i = 0; i < bands.size(); ++i) {
    const auto& b = bands[i];
    std::snprintf(buf, sizeof buf, "%zu,%g,%.9g,%.9g,%d,%d,%llu,%llu,%llu,%llu,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", i,
                  b.wavelength, b.E, b.E_rel, b.sweeps, int(b.converged), (unsigned long long)b.valid,
                  (unsigned long long)b.masked.nan, (unsigned long long)b.masked.inf,
                  (unsigned long long)b.masked.negative, (unsigned long long)b.masked.huge, b.error.nrmse,
                  b.error.rmse, b.error.log_rmse, b.error.rel_p50, b.error.rel_p90, b.error.rel_p99);
    csv += buf;
  }
  put("fit_bands.csv", csv);
  std::string tr = "band,wavelength_nm,sweep,seconds,E\n";
  for (size_t i = 0; i < bands.size(); ++i)
    for (size_t k = 0; k < bands[i].trace.size(); ++k) {
      std::snprintf(buf, sizeof buf, "%zu,%g,%zu,%.6f,%.9g\n", i, bands[i].wavelength, k,
                    bands[i].trace[k].seconds, bands[i].trace[k].E);
      tr += buf;
    }
  put("fit_trace.csv", tr);
}

}  // namespace facet::compress
