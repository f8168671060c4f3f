// Which interval of an ascending list of values holds x, in O(1): the lookup behind band
// interpolation (a spectral file's 195 bands, at each of the renderer's four wavelengths, at
// every evaluation) and the parameter grids of the RGL tables. A binary search there costs
// log2(n) branches that a random wavelength mispredicts half of the time; instead a uniform
// grid of cells over [v0, v_last] records, per cell, the interval holding the cell's start,
// and a query steps from there (no step for evenly spaced values, a few for uneven ones).
// The result is exactly that of the binary search (find_interval of rgl/warp2d.h): the steps
// check against the values themselves, so the grid's rounding never shows.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace facet {

class IntervalIndex {
 public:
  IntervalIndex() = default;
  /// values: ascending (equal neighbours allowed), kept by reference-free copy.
  explicit IntervalIndex(std::span<const float> values) : v_(values.begin(), values.end()) {
    const size_t n = v_.size();
    if (n < 2 || !(v_.back() > v_.front())) return;
    cells_ = uint32_t(std::min<size_t>(4 * n, 1u << 16));
    inv_cell_ = float(cells_) / (v_.back() - v_.front());
    start_.resize(cells_);
    uint32_t i = 0;
    for (uint32_t c = 0; c < cells_; ++c) {
      float edge = v_.front() + float(c) / inv_cell_;
      while (i + 2 < n && v_[i + 1] <= edge) ++i;
      start_[c] = i;
    }
  }

  /// The largest i in [0, n−2] with values[i] ≤ x; 0 if there is none (x below the first
  /// value, NaN) or fewer than two values.
  uint32_t interval(float x) const {
    const uint32_t n = uint32_t(v_.size());
    if (n < 2 || !(x >= v_[0])) return 0;
    if (x >= v_[n - 2]) return n - 2;
    uint32_t i = 0;
    if (cells_ > 0) {
      float c = (x - v_[0]) * inv_cell_;
      i = start_[std::min(uint32_t(c), cells_ - 1)];
    }
    while (i > 0 && v_[i] > x) --i;            // the grid's rounding, one way
    while (i + 2 < n && v_[i + 1] <= x) ++i;   // and the other; uneven spacing
    return i;
  }

  size_t size() const { return v_.size(); }

 private:
  std::vector<float> v_;
  std::vector<uint32_t> start_;
  uint32_t cells_ = 0;
  float inv_cell_ = 0;
};

}  // namespace facet
