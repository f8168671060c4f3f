// The content-hash fit cache (see fit_cache.h).
#include "compress/fit_cache.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"

namespace facet::compress {

namespace fs = std::filesystem;

uint64_t hash_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open file");
  std::vector<char> buf(1 << 20);
  uint64_t h = 0xcbf29ce484222325ull;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    h = fnv1a64(buf.data(), size_t(in.gcount()), h);
  }
  return h;
}

namespace {

}  // namespace

std::string fit_cache_path(const std::string& path, const CompressOptions& o) {
  if (o.cache_dir.empty()) return {};
  std::string key = str(preset_fingerprint(make_preset(o.preset)), "|", o.lambda_min, "|", o.lambda_max,
                        "|fbrdf", kFbrdfVersion);
  uint64_t h = fnv1a64(key.data(), key.size(), hash_file(path));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return (fs::path(o.cache_dir) / (fs::path(path).stem().string() + "." + o.preset + "." + hex + ".fbrdf"))
      .string();
}

CachedFit fit_cached(const std::string& path, const CompressOptions& o, BrdfPtr loaded) {
  CachedFit out;
  out.cache_path = fit_cache_path(path, o);
  if (!out.cache_path.empty()) {
    if (fs::exists(out.cache_path)) {
      bool model_read = false;
      try {
        out.brdf = load_fbrdf(out.cache_path);
        model_read = true;
        const std::string sidecar = out.cache_path + ".json";
        std::ifstream js(sidecar);
        if (!js) fail(sidecar, ": missing (the fit's report, written beside the cached fit)");
        try {
          out.report = nlohmann::json::parse(js);
        } catch (const nlohmann::json::exception& e) {
          fail(sidecar, ": not JSON (", json_message(e.what()), ")");
        }
        out.summary = FitSummary::from_json(out.report, sidecar);
        out.reused = true;
        return out;
      } catch (const std::exception& e) {
        out.brdf = nullptr;
        out.report = nlohmann::json();
        out.refit_reason = model_read ? str("the report of the cached fit ", out.cache_path, " cannot be used (",
                                            e.what(), ")")
                                      : str("the cached fit ", out.cache_path, " cannot be read (", e.what(), ")");
        // A cache entry that loads but lacks its report is not expected (the two are written
        // together): say so whether or not progress is on.
        if (model_read && !o.progress) std::fprintf(stderr, "facet: warning: refitting: %s\n", out.refit_reason.c_str());
      }
    } else {
      // The same file name and preset name under another key: the file's content, the preset's
      // contents, the fitter or the format changed.
      std::string stem = fs::path(path).stem().string() + "." + o.preset + ".";
      std::error_code ec;
      bool older = false;
      for (const auto& f : fs::directory_iterator(o.cache_dir, ec)) {
        std::string n = f.path().filename().string();
        older |= n.rfind(stem, 0) == 0 && f.path().extension() == ".fbrdf";
      }
      out.refit_reason = older ? str("no cached fit matches ", path, " as it is now with the current '", o.preset,
                                     "' preset, fitter and format (an older fit is in ", o.cache_dir,
                                     ": the file, the preset or the fitter changed)")
                               : str("no cached fit of ", path, " with preset '", o.preset, "' yet");
    }
    if (o.progress) std::fprintf(stderr, "facet: fitting: %s\n", out.refit_reason.c_str());
  }
  if (!loaded) {
    LoadOptions lo;
    lo.lambda_min = o.lambda_min;
    lo.lambda_max = o.lambda_max;
    loaded = load_measured(path, lo);
  }
  FitOptions fo;
  fo.preset = o.preset;
  fo.lambda_min = o.lambda_min;
  fo.lambda_max = o.lambda_max;
  fo.threads = o.threads;
  fo.progress = o.progress;
  fo.input_name = path;
  fo.input_file = path;
  FitResult fit = fit_brdf(*loaded, fo);
  out.brdf = fit.brdf;
  out.report = fit.report.to_json(true);
  out.summary = fit.report.summary();
  if (!out.cache_path.empty()) {
    fs::create_directories(o.cache_dir);
    save_fit(fit, out.cache_path);
    write_text_file_atomic(out.cache_path + ".json", out.report.dump(1) + "\n");
  }
  return out;
}

}  // namespace facet::compress
