// JSON and markdown forms of image-comparison results (see compare_report.h).
#include "analysis/compare/compare_report.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string percent(double e) { return fmt(e < 0.001 ? "%.3f %%" : "%.2f %%", e * 100.0); }

void row(std::ostringstream& os, const char* name, const ErrorStats& s) {
  os << "| " << name << " | " << s.count << " | ";
  if (s.count == 0) {
    os << "– | – | – | – | – | – | – | – |\n";
    return;
  }
  os << percent(s.mean) << " | " << percent(s.median) << " | " << percent(s.p95) << " | "
     << percent(s.p99) << " | " << percent(s.max) << " | " << fmt("%.4g", s.rmse) << " | "
     << percent(s.relative_rmse) << " | "
     << (std::isfinite(s.psnr_db) ? fmt("%.2f dB", s.psnr_db) : std::string("∞")) << " |\n";
}

void bias_row(std::ostringstream& os, const char* name, const BiasStats& s) {
  os << "| " << name << " | " << s.count << " | ";
  if (s.count == 0) {
    os << "– | – | – | – | – |\n";
    return;
  }
  os << percent(s.bias_rms()) << " | " << percent(s.bias_rms_lo()) << " – " << percent(s.bias_rms_hi()) << " | "
     << percent(s.observed_rms()) << " | " << percent(s.noise_rms()) << " | "
     << (s.significant() ? "yes" : "no") << " |\n";
}

}  // namespace

void to_json(nlohmann::json& j, const ErrorStats& s) {
  j = nlohmann::json::object();
  j["count"] = s.count;
  if (s.count == 0) return;
  j["mean"] = s.mean;
  j["median"] = s.median;
  j["p95"] = s.p95;
  j["p99"] = s.p99;
  j["max"] = s.max;
  j["rmse"] = s.rmse;
  j["relative_rmse"] = s.relative_rmse;
  j["psnr_db"] = std::isfinite(s.psnr_db) ? nlohmann::json(s.psnr_db) : nlohmann::json(nullptr);
  j["mean_reference_luminance"] = s.mean_reference;
}

void to_json(nlohmann::json& j, const CompareResult& r) {
  j = nlohmann::json::object();
  j["reference"] = r.reference_name;
  j["compressed"] = r.compressed_name;
  j["width"] = r.width;
  j["height"] = r.height;
  j["error_definition"] = "|Yc - Yr| / max(Yr, floor), Y = Rec. 709 luminance of linear RGB";
  j["mask"] = {{"source", r.mask_source}, {"pixels", r.all.count}};
  j["floor"] = {{"luminance", r.floor}, {"rule", r.floor_rule}};
  j["psnr_peak"] = {{"luminance", r.psnr_peak}, {"rule", r.psnr_peak_rule}};
  j["object"] = r.all;
  if (r.near_grazing && r.rest) {
    j["grazing_rule"] = "|cos| < cos 80° for the view or the light direction at the first hit (the light only where the pixel has a light sample)";
    j["near_grazing"] = *r.near_grazing;
    j["rest"] = *r.rest;
  }
}

std::string markdown_table(const CompareResult& r) {
  std::ostringstream os;
  os << "| pixels | count | mean | median | p95 | p99 | max | RMSE | rel. RMSE | PSNR |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  row(os, "object", r.all);
  if (r.near_grazing && r.rest) {
    row(os, "near grazing", *r.near_grazing);
    row(os, "rest", *r.rest);
  }
  return os.str();
}

std::string describe_method(const CompareResult& r) {
  std::ostringstream os;
  os << "relative error |B - A| / max(A, floor) on luminance; A = " << r.reference_name
     << " (reference), B = " << r.compressed_name << "\n"
     << "object pixels: " << r.mask_source << "; floor: " << fmt("%.4g", r.floor) << " ("
     << r.floor_rule << ")\n"
     << "RMSE on linear luminance; PSNR peak " << fmt("%.4g", r.psnr_peak) << " ("
     << r.psnr_peak_rule << ")";
  if (r.near_grazing) os << "; near grazing: view or light |cos| < cos 80°";
  os << "\n";
  return os.str();
}

void to_json(nlohmann::json& j, const BiasStats& s) {
  j = nlohmann::json::object();
  j["count"] = s.count;
  if (s.count == 0) return;
  j["compression_error_rms"] = s.bias_rms();
  j["interval_95"] = {s.bias_rms_lo(), s.bias_rms_hi()};
  j["mean_square"] = s.bias_ms;
  j["mean_square_se"] = s.bias_ms_se;
  j["observed_rms"] = s.observed_rms();
  j["noise_rms"] = s.noise_rms();
  j["noise_rms_reference"] = std::sqrt(s.noise_ms_reference);
  j["noise_rms_other"] = std::sqrt(s.noise_ms_other);
  j["significant"] = s.significant();
}

void to_json(nlohmann::json& j, const BiasResult& r) {
  j = nlohmann::json::object();
  j["reference"] = r.reference_name;
  j["other"] = r.other_name;
  j["floor"] = r.floor;
  j["luminance_variance"] = r.exact_variance ? "variance.Y of both renders"
                                             : "bounded from variance.R/G/B (channels taken as fully correlated)";
  j["isolated_pixels"] = r.isolated;
  j["map_window"] = 2 * r.map_radius + 1;
  j["method"] = describe_bias_method(r);
  j["object"] = r.all;
  if (r.near_grazing && r.rest) {
    j["near_grazing"] = *r.near_grazing;
    j["rest"] = *r.rest;
  }
}

std::string bias_markdown_table(const BiasResult& r) {
  std::ostringstream os;
  os << "| pixels | count | compression error (rel. RMS, noise removed) | 95 % interval | observed rel. RMS | noise rel. RMS | above noise |\n"
     << "|---|---:|---:|---:|---:|---:|:---:|\n";
  bias_row(os, "object", r.all);
  if (r.near_grazing && r.rest) {
    bias_row(os, "near grazing", *r.near_grazing);
    bias_row(os, "rest", *r.rest);
  }
  return os.str();
}

std::string describe_bias_method(const BiasResult& r) {
  std::ostringstream os;
  os << "compression error apart from noise: B = " << r.other_name << " against A = " << r.reference_name
     << ", two independent renders\n"
     << "per pixel (B - A)^2 - Var(A) - Var(B), Var from each render's "
     << (r.exact_variance ? "per-sample luminance variance (variance.Y) / spp"
                          : "RGB variances taken as fully correlated (an upper bound of the noise: the error is underestimated)")
     << ", relative to max(mean of A over the 8 neighbouring object pixels, floor " << fmt("%.4g", r.floor)
     << ")\n"
     << "averaged over the object pixels, square root: a relative RMS, which bounds the mean relative error; "
        "interval: ±2 standard errors of the mean over pixels";
  if (r.isolated) os << "; " << r.isolated << " isolated pixels normalised by their own A";
  os << "\n";
  return os.str();
}

}  // namespace facet::analysis
