// Markdown and JSON reports of `facet run` (see run_report.h).
#include "analysis/run/run_report.h"

#include <cmath>
#include <cstdio>

#include "brdf/util/error.h"
#include "compress/report.h"
#include "analysis/compare/gnuplot.h"

namespace facet::analysis {

using nlohmann::json;

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string bytes(double b) {
  if (b >= 1e6) return fmt("%.1f MB", b / 1e6);
  if (b >= 1e3) return fmt("%.1f kB", b / 1e3);
  return fmt("%.0f B", b);
}

double num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

std::string error_row(const std::string& name, const compress::ErrorStats& e) {
  return "| " + name + " | " + fmt("%.4g", e.nrmse) + " | " + fmt("%.4g", e.log_rmse) + " | " +
         fmt("%.2f %%", 100 * e.rel_p50) + " | " + fmt("%.2f %%", 100 * e.rel_p90) + " | " +
         fmt("%.2f %%", 100 * e.rel_p99) + " |\n";
}

}  // namespace

std::string run_report_markdown(const json& r) {
  std::string md;
  md += "# facet run: " + r.value("scene", std::string("?")) + "\n\n";
  const json film = r.value("film", json::object());
  md += str("Film ", film.value("width", 0), "×", film.value("height", 0), ", sensor range ",
            film.value("lambda_min", 0.0), "–", film.value("lambda_max", 0.0), " nm, ",
            r.value("spp", 0), " spp; compression preset `", r.value("preset", std::string()),
            "`.\n\n");
  if (r.contains("note")) md += "**" + r["note"].get<std::string>() + ".**\n\n";

  if (r.contains("fits") && !r["fits"].empty()) {
    md += "## Compression\n\n";
    md += "| measured file | input | compressed | ratio | bands | grid | precision / rank | fit time | peak memory | cache |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|\n";
    // Each fit's figures through the one typed summary (a fit report lacking one fails here,
    // naming the file and the key, not read as zeros or past the end of the JSON).
    std::vector<std::pair<const json*, compress::FitSummary>> fits;
    for (const json& f : r.at("fits")) {
      const std::string file = f.value("measured_file", std::string());
      if (!f.contains("report")) fail("facet run report: the fit of ", file, " has no key 'report'");
      fits.emplace_back(&f, compress::FitSummary::from_json(f.at("report"), "facet run report, fit of " + file));
    }
    for (const auto& [f, rep] : fits) {
      md += "| " + f->value("measured_file", std::string()) + " | " + bytes(double(rep.input_bytes)) + " | " +
            bytes(double(rep.output_bytes)) + " | " + fmt("%.0f×", rep.ratio) + " | " + std::to_string(rep.bands) +
            " | " + rep.grid + " | " + rep.precision + " / " + std::to_string(rep.basis_rank) + " | " +
            fmt("%.1f s", rep.total_seconds) + " | " + fmt("%.0f MB", rep.peak_rss_mb) + " | " +
            (f->value("reused_from_cache", false) ? "reused" : "fitted now") + " |\n";
    }
    md += "\nBRDF-space error of the fit (validation direction pairs; nrmse_cos: RMSE of fr·cosθi·cosθo "
          "relative to the RMS reference; log_rmse on log(1 + fr·cos); relative-error percentiles of fr):\n\n";
    md += "| material / pixel set | nrmse_cos | log_rmse | rel p50 | rel p90 | rel p99 |\n|---|---|---|---|---|---|\n";
    for (const auto& [f, rep] : fits) {
      std::string stem = f->value("measured_file", std::string());
      stem = stem.substr(stem.find_last_of('/') + 1);
      md += error_row(stem + ": all", rep.overall);
      md += error_row(stem + ": specular peak", rep.peak);
      md += error_row(stem + ": θi or θo > 80°", rep.grazing);
      md += error_row(stem + ": rest", rep.rest);
    }
    md += "\nInput bytes are those of the bands fitted (like for like); the bound is the fit's largest "
          "value off the grid over the band's largest data value (flagged above its limit):\n\n";
    for (const auto& [f, rep] : fits) {
      if (!rep.bound_checked) continue;
      const std::string reason = f->value("refit_reason", std::string());
      md += "- " + f->value("measured_file", std::string()) + ": bound " + fmt("%.3g", rep.bound_max_ratio) +
            " (limit " + fmt("%.3g", rep.bound_limit) + ", " + (rep.bound_ok ? "ok" : "EXCEEDED") + "); " +
            std::to_string(rep.no_data_nodes) + " no-data nodes masked; " +
            (reason.empty() ? std::string("reused from the cache") : "fitted: " + reason) + "\n";
    }
    md += "\n";
  }

  md += "## Renders\n\n| render | spp | time | samples/s | rays/s | NaN samples |\n|---|---|---|---|---|---|\n";
  for (const char* key : {"reference_render", "compressed_render", "high_spp_reference_render"}) {
    if (!r.contains(key)) continue;
    const json& x = r[key];
    md += str("| ", key == std::string("reference_render") ? "measured (reference)"
              : key == std::string("compressed_render") ? "compressed" : "measured, high spp (sweep reference)", " | ",
              x.value("spp", 0), " | ", fmt("%.2f s", num(x, "seconds")), " | ",
              fmt("%.3g", num(x, "samples_per_second")), " | ", fmt("%.3g", num(x, "rays_per_second")),
              " | ", x.value("nan_samples", 0), " |\n");
  }
  md += "\n";
  if (r.contains("compression_error")) {
    const json& b = r["compression_error"];
    const json& o = b["object"];
    md += "![measured | compressed | compression error](side_by_side.png)\n\n";
    md += "## Compression error, apart from Monte-Carlo noise\n\n";
    md += str("The compressed render (", r["compressed_render"].value("spp", 0), " spp) against the ",
              r["high_spp_reference_render"].value("spp", 0),
              "-spp measured render (another seed: independent noise). Object pixels: **",
              fmt("%.1f %%", 100 * num(o, "compression_error_rms")), "** relative RMS (95 % interval ",
              fmt("%.1f", 100 * o["interval_95"][0].get<double>()), "–", fmt("%.1f %%", 100 * o["interval_95"][1].get<double>()),
              "; it bounds the mean relative error), of an observed ", fmt("%.1f %%", 100 * num(o, "observed_rms")),
              " of which the noise of the two renders explains ", fmt("%.1f %%", 100 * num(o, "noise_rms")), ".\n\n");
    md += b.value("method", std::string()) + "\n";
    md += r.value("compression_error_markdown", std::string()) + "\n";
    if (r.contains("noise_self_check")) {
      // The check is two-sided: the noise estimate can be off either way.
      const json& c = r["noise_self_check"]["object"];
      const double ms = num(c, "mean_square"), se = num(c, "mean_square_se");
      const double t = se > 0 ? ms / se : 0.0;
      const bool ok = std::abs(t) <= 3.0;
      md += str("Noise self-check: the measured render (same spp as the compressed one) against the same high-spp "
                "render must read zero. Its mean square relative difference with the noise removed is ",
                fmt("%.2e", ms), " ± ", fmt("%.1e", se), " (", fmt("%+.1f", t), " standard errors; the noise's own is ",
                fmt("%.2e", num(c, "noise_rms") * num(c, "noise_rms")), "): ",
                ok ? "zero within 3 standard errors, as it must be."
                   : "**not zero within 3 standard errors: the noise estimate is off, and so are the figures above.**",
                "\n\n");
    }
    md += "![compression error | noise floor](compression_error.png)\n\n";
  }
  if (r.contains("comparison")) {
    md += "## Image error, noise included (compressed against measured, same spp and seed)\n\n";
    md += "What the two images show side by side: Monte-Carlo noise and compression error together.\n\n";
    md += r.value("comparison_markdown", std::string()) + "\n";
    md += r.value("comparison_method", std::string()) + "\n\n";
    md += "![relative-error heatmap](heatmap.png)\n\n";
  }
  if (r.contains("comparison_against_high_spp_markdown")) {
    md += str("The compressed render against the ", r["high_spp_reference_render"].value("spp", 0),
              "-spp measured render (less of the difference is the reference's own noise):\n\n");
    md += r["comparison_against_high_spp_markdown"].get<std::string>() + "\n";
  }
  if (r.contains("sweep")) {
    md += "## Error against run time\n\n";
    md += "Each material rendered at 1, 2, 4, … spp with a different seed, its relative RMS error "
          "(noise included) measured against the high-spp measured render: the measured curve falls "
          "with spp (Monte-Carlo noise, ∝ 1/√spp) down to the high-spp render's own noise (the floor "
          "line); the compressed curve levels off near the compression error (the other line). From "
          "2 spp on, each render's noise-removed compression error is listed: it must not depend on spp.\n\n";
    md += "![error against time](error_vs_time.png)\n\n";
    md += "| material | spp | time | rel. RMS (noise incl.) | compression error (95 % interval) | mean rel. error | median |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const json& s : r["sweep"]) {
      std::string ce = "–";
      if (s.contains("compression_error")) {
        const json& c = s["compression_error"];
        ce = fmt("%.2f %%", 100 * num(c, "rms")) + " (" + fmt("%.2f", 100 * c["interval_95"][0].get<double>()) + "–" +
             fmt("%.2f %%", 100 * c["interval_95"][1].get<double>()) + ")";
      }
      md += str("| ", s.value("material", std::string()), " | ", s.value("spp", 0), " | ",
                fmt("%.3f s", num(s, "seconds")), " | ", fmt("%.2f %%", 100 * num(s, "observed_relative_rms")), " | ", ce,
                " | ", fmt("%.2f %%", 100 * num(s, "mean_relative_error")), " | ",
                fmt("%.2f %%", 100 * num(s, "median_relative_error")), " |\n");
    }
    md += "\n";
  }
  if (r.contains("fit_plot")) {
    md += "## Fit error against fit time\n\n![fit error against time](fit_error_vs_time.png)\n\n";
  }
  if (r.contains("frontier_markdown")) {
    md += "## Size against error: one point per preset\n\n";
    md += str("Each preset's fits (from the cache where their inputs are unchanged; the fit time is the "
              "fit's own, from its report) rendered at ", r.value("spp", 0), " spp with the compressed "
              "render's seed, and measured like the compression error above: against the high-spp measured "
              "render, noise removed. The RMS bounds the mean relative error from above. The 5×5 windows are "
              "the compression-error map's (its RMS over each pixel's 5×5 neighbourhood): their mean lies "
              "between the mean relative error and the RMS where the error is above the noise floor, and "
              "their 95th percentile stands for the p95 of the converged error (beside it, the noise map's "
              "p95: a window p95 near it is mostly noise). BRDF space: nrmse_cos on the fit's validation "
              "pairs (`facet fit`'s report), and of the pairs beyond 80°. The peak memory is that of the "
              "process that made the fit (in `facet run`, the whole run so far; `bench_fit` fits each preset in a "
              "process of its own). In memory: the tables each material holds to render (data, CDFs, lookup "
              "tables; a fit's bands as evaluated, in float), where the measured file's, for the bands rendered, "
              "are ", fmt("%.1f MB", num(r, "frontier_measured_memory_bytes") / 1e6), ".\n\n");
    md += r["frontier_markdown"].get<std::string>() + "\n";
    for (const json& plot : r.value("frontier_plots", json::array()))
      md += "![" + plot.get<std::string>() + "](" + plot.get<std::string>() + ")\n\n";
  }
  if (r.contains("total_seconds")) md += fmt("Total run time %.1f s.\n", num(r, "total_seconds"));
  return md;
}

void write_run_report(const std::string& dir, const json& report) {
  write_text_file_atomic(dir + "/report.json", report.dump(2) + "\n");
  write_text_file_atomic(dir + "/report.md", run_report_markdown(report));
}

}  // namespace facet::analysis
