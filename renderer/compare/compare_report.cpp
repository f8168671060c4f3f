// JSON and markdown forms of image-comparison results (see compare_report.h).
#include "renderer/compare/compare_report.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace facet::render {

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

}  // namespace facet::render
