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
  prob_.resize(w.size());
  cdf_.resize(w.size() + 1);
  cdf_[0] = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    prob_[i] = w[i] / sum;
    cdf_[i + 1] = cdf_[i] + prob_[i];
  }
  cdf_.back() = 1.0;
}

size_t Distribution1D::sample_discrete(float u, float* prob, float* u_remapped) const {
  size_t n = prob_.size();
  size_t i = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(u)) - cdf_.begin());
  i = std::min(n - 1, i == 0 ? 0 : i - 1);
  while (prob_[i] == 0 && i + 1 < n) ++i;  // never land on an empty bin
  while (prob_[i] == 0 && i > 0) --i;
  if (prob) *prob = float(prob_[i]);
  if (u_remapped) {
    double r = prob_[i] > 0 ? (double(u) - cdf_[i]) / prob_[i] : 0.5;
    *u_remapped = float(std::clamp(r, 0.0, 0.99999994));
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
