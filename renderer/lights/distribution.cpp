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

Distribution2D::Distribution2D(const std::vector<double>& w, int width, int height)
    : width_(width), height_(height) {
  std::vector<double> row_sums(height, 0.0), row(width);
  row_cdf_.resize(size_t(height) * (width + 1));
  row_guide_.resize(size_t(height) * width);
  for (int y = 0; y < height; ++y) {
    std::copy(w.begin() + size_t(y) * width, w.begin() + size_t(y + 1) * width, row.begin());
    row_sums[y] = sanitize(row.data(), width);
    build_cdf(row.data(), width, &row_cdf_[size_t(y) * (width + 1)], &row_guide_[size_t(y) * width]);
  }
  marginal_ = Distribution1D(row_sums);
}

Vec2 Distribution2D::sample(Vec2 u, float* pdf) const {
  float py, px, uy, ux;
  size_t y = marginal_.sample_discrete(u.y, &py, &uy);
  size_t x = sample_cdf(&row_cdf_[y * (width_ + 1)], &row_guide_[y * width_], width_, u.x, &px, &ux);
  if (pdf) *pdf = py * px * float(width_) * float(height_);
  return {(float(x) + ux) / float(width_), (float(y) + uy) / float(height_)};
}

float Distribution2D::pdf(Vec2 p) const {
  int x = std::clamp(int(p.x * width_), 0, width_ - 1);
  int y = std::clamp(int(p.y * height_), 0, height_ - 1);
  const float* cdf = &row_cdf_[size_t(y) * (width_ + 1)];
  return marginal_.probability(y) * (cdf[x + 1] - cdf[x]) * float(width_) * float(height_);
}

}  // namespace facet::render
