// Piecewise-constant distributions for importance sampling (pbrt-v4 PiecewiseConstant1D/2D):
// a 1-D one over [0,1) for choosing triangles by area and image rows, and a 2-D one over an
// image (rows by marginal, then the column within the row). Zero weights get zero density.
#pragma once

#include <cstddef>
#include <vector>

#include "brdf/vec.h"

namespace facet::render {

class Distribution1D {
 public:
  Distribution1D() = default;
  /// Weights ≥ 0 (at least one > 0, else uniform).
  explicit Distribution1D(std::vector<double> weights);
  /// Discrete: index i with probability p_i, and u re-scaled into [0,1) within the bin.
  size_t sample_discrete(float u, float* prob = nullptr, float* u_remapped = nullptr) const;
  float probability(size_t i) const { return float(prob_[i]); }
  size_t size() const { return prob_.size(); }
  double total() const { return total_; }

 private:
  std::vector<double> cdf_, prob_;
  double total_ = 0;
};

class Distribution2D {
 public:
  Distribution2D() = default;
  /// weights row-major, width × height.
  Distribution2D(const std::vector<double>& weights, int width, int height);
  /// A point in [0,1)² and its density with respect to area in [0,1)².
  Vec2 sample(Vec2 u, float* pdf) const;
  float pdf(Vec2 p) const;

 private:
  int width_ = 0, height_ = 0;
  Distribution1D marginal_;
  std::vector<Distribution1D> rows_;
};

}  // namespace facet::render
