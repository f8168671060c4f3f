// The fit cache: a fit of a measured file is stored as CACHE/<stem>.<preset>.<hash>.fbrdf, the
// hash covering the input file's bytes, everything in the preset that changes a fit and the
// fitter's version (preset_fingerprint), the sensor range and the format version,
// with the fit's full report beside it (<same>.fbrdf.json). A later run with unchanged inputs
// loads the file instead of fitting again; a corrupt or stale entry is refitted and replaced,
// and the refit says why (on stderr with progress on, and in CachedFit::refit_reason). An entry
// whose sidecar is missing or not a whole fit report is refitted too, with a warning on stderr
// (progress or not): a reused fit has the same report, and the same summary, as a fresh one.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "compress/compress.h"
#include "compress/report.h"

namespace facet::compress {

struct CachedFit {
  BrdfPtr brdf;             ///< the factored model
  std::string cache_path;   ///< the .fbrdf file (empty when options.cache_dir is empty)
  bool reused = false;      ///< true: loaded from the cache, no fit was run
  std::string refit_reason; ///< why a fit was run (no entry yet, an older preset or fitter, unreadable)
  nlohmann::json report;    ///< FitReport::to_json of the fit (from the cache's sidecar if reused)
  FitSummary summary;       ///< its key figures (FitReport::summary, or read from the sidecar)
};

/// Where the fit of `measured_path` under `options` is cached ("" without a cache folder).
std::string fit_cache_path(const std::string& measured_path, const CompressOptions& options);
/// FNV-1a 64 of a file's bytes, read in 1 MiB steps (the cache key's part of the input, and
/// what `facet batch` records to see an edited input); errors name the file.
uint64_t hash_file(const std::string& path);

/// Fit `measured_path` (or reuse its cached fit). `loaded`, if given, is the file already
/// loaded with the options' band range, so it is not read twice.
CachedFit fit_cached(const std::string& measured_path, const CompressOptions& options,
                     BrdfPtr loaded = nullptr);

}  // namespace facet::compress
