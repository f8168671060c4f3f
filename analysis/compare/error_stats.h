// Summary statistics of a per-pixel relative-error image over a set of pixels: mean, median,
// 95th / 99th percentile, maximum, RMSE on linear luminance, relative RMSE and PSNR.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace facet::analysis {

struct ErrorStats {
  size_t count = 0;  // pixels in the set; 0 = an empty set, every other field then 0
  // Of the per-pixel relative error e = |Yc - Yr| / max(Yr, floor), as a fraction.
  double mean = 0, median = 0, p95 = 0, p99 = 0, max = 0;
  double rmse = 0;           // sqrt(mean((Yc - Yr)^2)) on linear luminance
  double relative_rmse = 0;  // sqrt(mean(e^2)): relMSE with the floor in the denominator
  double psnr_db = 0;        // 10 log10(peak^2 / MSE); +inf when MSE = 0
  double mean_reference = 0; // mean reference luminance Yr over the set
};

/// Percentile p in [0, 1] of sorted values by linear interpolation between closest ranks
/// (Hyndman & Fan type 7, numpy's default): h = (n - 1) p, v[floor h] + frac(h) (v[ceil h] -
/// v[floor h]). `sorted` must be non-empty and ascending.
double percentile_sorted(const std::vector<float>& sorted, double p);

/// Statistics over the pixels i with select[i] != 0. `error`, `ref_lum`, `cmp_lum`, `select`
/// have one entry per pixel; `peak` is the PSNR peak luminance. Deterministic for any number of
/// threads.
ErrorStats error_stats(const std::vector<float>& error, const std::vector<float>& ref_lum,
                       const std::vector<float>& cmp_lum, const std::vector<uint8_t>& select,
                       double peak);

}  // namespace facet::analysis
