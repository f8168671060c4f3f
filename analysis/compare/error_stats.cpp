// Summary statistics of relative-error images (see error_stats.h).
#include "analysis/compare/error_stats.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "brdf/util/error.h"

namespace facet::analysis {

double percentile_sorted(const std::vector<float>& v, double p) {
  if (v.empty()) fail("percentile of an empty set");
  double h = (double(v.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  size_t lo = size_t(std::floor(h));
  size_t hi = std::min(lo + 1, v.size() - 1);
  return double(v[lo]) + (h - double(lo)) * (double(v[hi]) - double(v[lo]));
}

ErrorStats error_stats(const std::vector<float>& error, const std::vector<float>& ref_lum,
                       const std::vector<float>& cmp_lum, const std::vector<uint8_t>& select,
                       double peak) {
  size_t n = error.size();
  if (ref_lum.size() != n || cmp_lum.size() != n || select.size() != n)
    fail("error_stats: per-pixel arrays of different sizes");
  ErrorStats s;
  std::vector<float> chosen;
  chosen.reserve(n);
  // Sums in double, in pixel order: the same result for any thread count. At most 2^28
  // pixels (read_image's limit), so the rounding of these sums stays far below 1e-6.
  double sum_e = 0, sum_e2 = 0, sum_d2 = 0, sum_ref = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!select[i]) continue;
    double e = error[i];
    double d = double(cmp_lum[i]) - double(ref_lum[i]);
    chosen.push_back(error[i]);
    sum_e += e;
    sum_e2 += e * e;
    sum_d2 += d * d;
    sum_ref += ref_lum[i];
  }
  s.count = chosen.size();
  if (s.count == 0) return s;
  double inv = 1.0 / double(s.count);
  tbb::parallel_sort(chosen.begin(), chosen.end());
  s.mean = sum_e * inv;
  s.median = percentile_sorted(chosen, 0.50);
  s.p95 = percentile_sorted(chosen, 0.95);
  s.p99 = percentile_sorted(chosen, 0.99);
  s.max = chosen.back();
  double mse = sum_d2 * inv;
  s.rmse = std::sqrt(mse);
  s.relative_rmse = std::sqrt(sum_e2 * inv);
  s.psnr_db = mse > 0.0 ? 10.0 * std::log10(peak * peak / mse)
                        : std::numeric_limits<double>::infinity();
  s.mean_reference = sum_ref * inv;
  return s;
}

}  // namespace facet::analysis
