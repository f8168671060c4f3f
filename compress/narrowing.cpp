// The narrowing table W(θd), measured from the input (see narrowing.h).
#include "compress/narrowing.h"

#include <algorithm>
#include <cmath>

#include "brdf/angles.h"
#include "brdf/vec.h"
#include "compress/resample.h"

namespace facet::compress {

namespace {
// The band-summed value at a (θh, φh, θd, φd) position; NaN where a direction is below the
// horizon or grazing, or the data are not finite and positive.
double summed_value(const Brdf& brdf, std::span<const float> lambdas, const HalfDiff& a, std::vector<float>& buf) {
  Vec3 wi, wo;
  half_diff_to_dirs(a, wi, wo);
  if (!(wi.z >= kGrazingCos) || !(wo.z >= kGrazingCos)) return std::nan("");
  if (lambdas.empty()) brdf.eval_bands(wi, wo, buf);
  else brdf.eval(wi, wo, lambdas, buf);
  double s = 0;
  for (float v : buf) {
    if (!std::isfinite(v) || v < 0) return std::nan("");
    s += v;
  }
  return s;
}
}  // namespace

NarrowingEstimate estimate_narrowing(const Brdf& brdf, std::span<const float> lambdas, const GridSpec& grid) {
  NarrowingEstimate est;
  const int nd = grid.theta_d.n;
  est.half_width.assign(nd, 0.f);
  std::vector<float> buf(lambdas.empty() ? brdf.bands().size() : lambdas.size());
  if (buf.empty()) return est;
  // θh samples dense near the pole (square-root spacing, as the fit grid's), up to 80°.
  constexpr int kTh = 160;
  std::vector<double> th(kTh + 1);
  for (int k = 0; k <= kTh; ++k) th[k] = (80.0 * kPiD / 180) * double(k) * k / (double(kTh) * kTh);
  const int nph = grid.phi_h.n > 1 ? 4 : 1;
  const double ph_span = double(grid.phi_h.hi) - grid.phi_h.lo;
  std::vector<double> prof(kTh + 1);
  for (int j = 0; j < nd; ++j) {
    HalfDiff a;
    a.theta_d = float(grid.theta_d.node(j));
    int valid = 0;
    for (int k = 0; k <= kTh; ++k, valid = k) {
      double sum = 0;
      int n = 0;
      for (int p = 0; p < nph; ++p)
        for (double pd : {0.0, 0.25 * kPiD, 0.5 * kPiD, 0.75 * kPiD}) {
          a.theta_h = float(th[k]);
          a.phi_h = float(grid.phi_h.lo + ph_span * p / nph);
          a.phi_d = float(pd);
          double v = summed_value(brdf, lambdas, a, buf);
          if (std::isfinite(v)) {
            sum += v;
            ++n;
          }
        }
      if (n == 0) break;
      prof[k] = sum / n;
    }
    if (valid < 8) continue;
    const double top = prof[0];
    const double floor = *std::min_element(prof.begin(), prof.begin() + valid);
    if (!(top > 0) || !(top >= kPeakContrast * floor)) continue;
    const double half = floor + 0.5 * (top - floor);
    for (int k = 1; k < valid; ++k)
      if (prof[k] <= half) {
        const double t = (prof[k - 1] - half) / std::max(1e-300, prof[k - 1] - prof[k]);
        est.half_width[j] = float(th[k - 1] + t * (th[k] - th[k - 1]));
        break;
      }
  }
  int ref = -1;
  for (int j = 0; j < nd; ++j)
    if (est.half_width[j] > 0) {
      ++est.measured_rows;
      if (ref < 0) ref = j;
    }
  if (est.measured_rows < 3) return est;
  std::vector<float> w(nd, 0.f);
  const double t0 = std::tan(double(est.half_width[ref]));
  for (int j = 0; j < nd; ++j)
    if (est.half_width[j] > 0)
      w[j] = float(std::clamp(std::tan(double(est.half_width[j])) / t0, double(kMinNarrowing), double(kMaxNarrowing)));
  // Unmeasured rows: the nearest measured row's factor (the lower one on a tie).
  for (int j = 0; j < nd; ++j) {
    if (est.half_width[j] > 0) continue;
    for (int d = 1; d < nd; ++d) {
      if (j - d >= 0 && est.half_width[j - d] > 0) { w[j] = w[j - d]; break; }
      if (j + d < nd && est.half_width[j + d] > 0) { w[j] = w[j + d]; break; }
    }
  }
  double dev = 0;
  for (float x : w) dev = std::max(dev, std::abs(double(x) - 1.0));
  if (dev >= kNarrowingNoise) est.w = std::move(w);
  return est;
}

}  // namespace facet::compress
