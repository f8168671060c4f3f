// Piecewise-constant distributions (see distribution.h).
#include "renderer/lights/distribution.h"

#include <algorithm>
#include <cmath>

namespace facet::render {

Distribution1D::Distribution1D(std::vector<double> w) {
  total_ = 0;
  for (double& x : w) {
    if (!(x > 0) || !std::isfinite(x)) x = 0;
    total_ += x;
  }
  if (w.empty()) w.push_back(1.0);
  if (!(total_ > 0)) {
    std::fill(w.begin(), w.end(), 1.0);
    total_ = 0;  // report "nothing to sample" while staying usable
  }
  double sum = 0;
  for (double x : w) sum += x;
  size_t n = w.size();
  cdf_.resize(n + 1);
  double acc = 0;
  cdf_[0] = 0.f;
  for (size_t i = 0; i < n; ++i) {
    acc += w[i];
    // Zero-weight bins keep exactly the previous value; the last entry is exactly 1.
    cdf_[i + 1] = w[i] > 0 ? float(acc / sum) : cdf_[i];
  }
  for (size_t i = n; i > 0 && cdf_[i] == cdf_[n]; --i) cdf_[i] = 1.f;
  guide_.resize(n);
  size_t i = 0;
  for (size_t j = 0; j < n; ++j) {
    float t = float(double(j) / double(n));
    while (i + 1 < n && cdf_[i + 1] <= t) ++i;
    guide_[j] = uint32_t(i);
  }
}

size_t Distribution1D::sample_discrete(float u, float* prob, float* u_remapped) const {
  size_t n = size();
  u = std::clamp(u, 0.f, 0.99999994f);
  if (!(u == u)) u = 0.f;
  size_t i = guide_[std::min(n - 1, size_t(double(u) * double(n)))];
  while (i + 1 < n && cdf_[i + 1] <= u) ++i;  // the first bin with cdf[i] ≤ u < cdf[i + 1]
  while (probability(i) == 0 && i + 1 < n) ++i;  // never land on an empty bin
  while (probability(i) == 0 && i > 0) --i;
  float p = probability(i);
  if (prob) *prob = p;
  if (u_remapped) {
    float r = p > 0 ? (u - cdf_[i]) / p : 0.5f;
    *u_remapped = std::clamp(r, 0.f, 0.99999994f);
  }
  return i;
}

Distribution2D::Distribution2D(const std::vector<double>& w, int width, int height)
    : width_(width), height_(height) {
  std::vector<double> row_sums(height, 0.0);
  rows_.reserve(height);
  for (int y = 0; y < height; ++y) {
    std::vector<double> row(w.begin() + size_t(y) * width, w.begin() + size_t(y + 1) * width);
    for (double x : row) row_sums[y] += (x > 0 && std::isfinite(x)) ? x : 0;
    rows_.emplace_back(std::move(row));
  }
  marginal_ = Distribution1D(row_sums);
}

Vec2 Distribution2D::sample(Vec2 u, float* pdf) const {
  float py, px, uy, ux;
  size_t y = marginal_.sample_discrete(u.y, &py, &uy);
  size_t x = rows_[y].sample_discrete(u.x, &px, &ux);
  if (pdf) *pdf = py * px * float(width_) * float(height_);
  return {(float(x) + ux) / float(width_), (float(y) + uy) / float(height_)};
}

float Distribution2D::pdf(Vec2 p) const {
  int x = std::clamp(int(p.x * width_), 0, width_ - 1);
  int y = std::clamp(int(p.y * height_), 0, height_ - 1);
  return marginal_.probability(y) * rows_[y].probability(x) * float(width_) * float(height_);
}

}  // namespace facet::render
