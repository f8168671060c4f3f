// Piecewise-constant distributions (see distribution.h).
#include "renderer/lights/distribution.h"

#include <algorithm>
#include <cmath>

namespace facet::render {
namespace {

// Normalised CDF (n + 1 entries, exactly 0 and 1 at the ends; a zero-weight bin keeps the
// previous value, so its width is exactly zero) and the guide table of n entries.
void build_cdf(const double* w, size_t n, float* cdf, uint32_t* guide) {
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += w[i];
  double acc = 0;
  cdf[0] = 0.f;
  for (size_t i = 0; i < n; ++i) {
    acc += w[i];
    cdf[i + 1] = w[i] > 0 ? float(acc / sum) : cdf[i];
  }
  for (size_t i = n; i > 0 && cdf[i] == cdf[n]; --i) cdf[i] = 1.f;
  size_t i = 0;
  for (size_t j = 0; j < n; ++j) {
    float t = float(double(j) / double(n));
    while (i + 1 < n && cdf[i + 1] <= t) ++i;
    guide[j] = uint32_t(i);
  }
}

size_t sample_cdf(const float* cdf, const uint32_t* guide, size_t n, float u, float* prob, float* u_remapped) {
  u = std::clamp(u, 0.f, 0.99999994f);
  if (!(u == u)) u = 0.f;
  size_t i = guide[std::min(n - 1, size_t(double(u) * double(n)))];
  while (i + 1 < n && cdf[i + 1] <= u) ++i;  // the first bin with cdf[i] ≤ u < cdf[i + 1]
  while (cdf[i + 1] - cdf[i] == 0 && i + 1 < n) ++i;  // never land on an empty bin
  while (cdf[i + 1] - cdf[i] == 0 && i > 0) --i;
  float p = cdf[i + 1] - cdf[i];
  if (prob) *prob = p;
  if (u_remapped) {
    float r = p > 0 ? (u - cdf[i]) / p : 0.5f;
    *u_remapped = std::clamp(r, 0.f, 0.99999994f);
  }
  return i;
}

// Weights made finite and ≥ 0; all-zero rows become uniform (total stays 0).
double sanitize(double* w, size_t n) {
  double total = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(w[i] > 0) || !std::isfinite(w[i])) w[i] = 0;
    total += w[i];
  }
  if (!(total > 0))
    for (size_t i = 0; i < n; ++i) w[i] = 1.0;
  return total > 0 ? total : 0;
}

}  // namespace

Distribution1D::Distribution1D(std::vector<double> w) {
  if (w.empty()) w.push_back(0.0);
  total_ = sanitize(w.data(), w.size());
  cdf_.resize(w.size() + 1);
  guide_.resize(w.size());
  build_cdf(w.data(), w.size(), cdf_.data(), guide_.data());
}

size_t Distribution1D::sample_discrete(float u, float* prob, float* u_remapped) const {
  return sample_cdf(cdf_.data(), guide_.data(), size(), u, prob, u_remapped);
}

double AliasTable::build(const double* weights, size_t n, Bin* bins, float* prob) {
  std::vector<double> w(weights, weights + n);
  double total = sanitize(w.data(), n);
  double sum = total > 0 ? total : double(n);  // sanitize made them uniform
  // Vose: scaled weights n·p_i; bins below 1 ("small") are topped up from bins above 1.
  std::vector<double> q(n);
  std::vector<uint32_t> small, large;
  for (size_t i = 0; i < n; ++i) {
    prob[i] = float(w[i] / sum);
    q[i] = w[i] / sum * double(n);
    (q[i] < 1.0 ? small : large).push_back(uint32_t(i));
  }
  while (!small.empty() && !large.empty()) {
    uint32_t s = small.back(), l = large.back();
    small.pop_back();
    bins[s] = {float(q[s]), l};
    q[l] -= 1.0 - q[s];
    if (q[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left is 1 up to rounding: kept whole.
  for (uint32_t i : large) bins[i] = {1.f, i};
  for (uint32_t i : small) bins[i] = {1.f, i};
  // A zero-weight bin is never kept (u_coin < 0 is false), so it is never returned. Rounding
  // cannot leave one among the remainder above (its deficit of 1 would need a large bin to
  // fill), but should it, its alias goes to the heaviest bin rather than to itself.
  size_t heaviest = size_t(std::max_element(w.begin(), w.end()) - w.begin());
  for (size_t i = 0; i < n; ++i)
    if (!(w[i] > 0)) {
      bins[i].keep = 0.f;
      if (bins[i].alias == i) bins[i].alias = uint32_t(heaviest);
    }
  return total;
}

AliasTable::AliasTable(const std::vector<double>& weights) {
  const double none = 0.0;  // no weights: one bin (build() makes it uniform)
  const size_t n = std::max<size_t>(1, weights.size());
  bins_.resize(n);
  prob_.resize(n);
  build(weights.empty() ? &none : weights.data(), n, bins_.data(), prob_.data());
}

}  // namespace facet::render
