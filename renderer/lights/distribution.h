// Piecewise-constant distributions for importance sampling (pbrt-v4 PiecewiseConstant1D/2D):
// a 1-D one over [0,1) for choosing triangles by area and image rows, and a 2-D one over an
// image (rows by marginal, then the column within the row). Zero weights get zero density.
// Discrete sampling inverts the CDF with a guide table (Chen & Asau 1974, the "cutpoint
// method"): the bin of u·n gives a starting index, so a search takes O(1) steps on average.
#pragma once

#include <cstddef>
#include <cstdint>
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
  float probability(size_t i) const { return cdf_[i + 1] - cdf_[i]; }
  size_t size() const { return cdf_.size() - 1; }
  double total() const { return total_; }

 private:
  // Single-precision CDF (the probability of bin i is cdf_[i+1] − cdf_[i], exactly what
  // sampling uses; zero-weight bins have exactly zero width): small, so that a lat-long map's
  // tables stay in cache.
  std::vector<float> cdf_;
  std::vector<uint32_t> guide_;  ///< guide_[j]: the first bin i with cdf_[i + 1] > j / guide_.size()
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
  // The rows' CDFs and guide tables in two contiguous arrays (height × (width + 1) and
  // height × width): one row's data lie together, with no pointer to chase.
  std::vector<float> row_cdf_;
  std::vector<uint32_t> row_guide_;
};

}  // namespace facet::render
