// The bands a fit keeps, chosen by how well the data interpolate between them (see
// band_selection.h).
#include "compress/band_selection.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace facet::compress {

double interpolation_error(const Resampled& data, size_t a, size_t c, size_t b) {
  const double t = (double(data.wavelengths[c]) - data.wavelengths[a]) / (double(data.wavelengths[b]) - data.wavelengths[a]);
  const float *va = data.band(a), *vc = data.band(c), *vb = data.band(b);
  const SampleSet& s = data.samples;
  double se = 0;
  size_t n = 0;
  for (size_t j = 0; j < s.size(); ++j) {
    if (std::isnan(va[j]) || std::isnan(vb[j]) || std::isnan(vc[j])) continue;  // masked
    const double cos_i = std::max(0.0, double(s.wi[j].z));
    const double f = (1 - t) * va[j] + t * vb[j];
    const double l = std::log1p(std::max(0.0, f * cos_i)) - std::log1p(std::max(0.0, double(vc[j]) * cos_i));
    se += l * l;
    ++n;
  }
  return n ? std::sqrt(se / double(n)) : 0.0;
}

std::vector<size_t> select_fit_bands(const Resampled& data, double tol) {
  const size_t nb = data.wavelengths.size();
  std::vector<size_t> keep;
  if (nb < 3 || data.kind == BandKind::Rgb || !(tol > 0)) {
    for (size_t b = 0; b < nb; ++b) keep.push_back(b);
    return keep;
  }
  // Whether every band strictly between a and b interpolates within tol (in parallel).
  auto holds = [&](size_t a, size_t b) {
    std::vector<double> e(b - a - 1);
    tbb::parallel_for(a + 1, b, [&](size_t c) { e[c - a - 1] = interpolation_error(data, a, c, b); });
    for (double x : e)
      if (!(x <= tol)) return false;
    return true;
  };
  // From each kept band a, the farthest b that holds: steps doubled until one fails, then a
  // bisection between the last that held and the first that failed (a span that holds is
  // taken to hold when shortened: each band's interpolation error is nearly monotone in the
  // span; the check is exact for the span kept).
  size_t a = 0;
  keep.push_back(0);
  while (a + 1 < nb) {
    size_t good = a + 1, step = 1;  // a + 1 always holds (nothing between)
    while (good + step < nb && holds(a, good + step)) {
      good += step;
      step *= 2;
    }
    size_t bad = good + step;  // the first span found not to hold; past the end: the last band decides
    if (bad >= nb) {
      bad = nb - 1;
      if (good < bad && holds(a, bad)) good = bad;
    }
    while (bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      if (holds(a, mid)) good = mid;
      else bad = mid;
    }
    keep.push_back(good);
    a = good;
  }
  return keep;
}

Resampled band_subset(Resampled data, const std::vector<size_t>& keep) {
  // In place: band keep[i] to position i (keep[i] ≥ i, so each copy reads ahead of where it writes).
  const size_t n = data.samples.size();
  for (size_t i = 0; i < keep.size(); ++i) {
    const size_t b = keep[i];
    data.wavelengths[i] = data.wavelengths[b];
    data.masked[i] = data.masked[b];
    if (b != i) std::copy_n(data.values.begin() + ptrdiff_t(b * n), n, data.values.begin() + ptrdiff_t(i * n));
  }
  data.wavelengths.resize(keep.size());
  data.masked.resize(keep.size());
  data.values.resize(keep.size() * n);
  return data;
}

}  // namespace facet::compress
