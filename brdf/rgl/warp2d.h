// Piecewise-bilinear 2-D tables and warps on the unit square, optionally conditioned on D
// extra parameters with linear interpolation between the parameter grid values — the
// "Marginal2D" of the RGL reference loader (powitacq, Dupuy & Jakob 2018) and of Mitsuba 3
// (core/distr_2d.h). Same algorithm, so the same numbers:
//  - the 2-D density is bilinear between the nodes of a width × height grid spanning [0,1]²
//    (x fastest in memory, then y, then the parameters, the last parameter fastest);
//  - a Distribution normalises each slice and builds a marginal CDF over rows and conditional
//    CDFs along each row (trapezoid sums in double), so that sample() inverts them with the
//    quadratic formula of a linear density and invert() is its exact inverse;
//  - a Table keeps the values as they are and only evaluates them (ndf, sigma, spectra);
//  - between parameter values everything (data and CDFs) is interpolated linearly with the
//    weight clamped to [0, 1], so beyond the ends of a parameter grid the end slice is used.
// Deviations from powitacq, all in cases where it returns NaN or inf: a slice whose integral
// is zero (or not finite) is sampled uniformly, and the square roots and divisions of the
// inversion are guarded.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "brdf/util/interval_index.h"
#include "brdf/vec.h"

namespace facet {

/// The interval [i, i+1] of an ascending sequence that holds a value: the largest i in
/// [0, size−2] with pred(i) true (0 if there is none). pred must be true then false.
template <typename Pred>
uint32_t find_interval(uint32_t size, const Pred& pred) {
  if (size < 2) return 0;
  uint32_t lo = 1, hi = size - 1;  // search [1, size−2] for the first index with pred false
  while (lo < hi) {
    uint32_t mid = lo + (hi - lo) / 2;
    if (pred(mid)) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}

template <int D>
class Warp2D {
 public:
  enum class Kind { Distribution, Table };

  Warp2D() = default;
  /// data: Π param sizes · height · width values; params: D ascending value lists (each of
  /// size ≥ 1). width and height must be ≥ 2.
  Warp2D(uint32_t width, uint32_t height, std::vector<float> data,
         std::array<std::vector<float>, D> params, Kind kind);
  /// A Table of `channels` values a node, stored together ([parameters…][height][width][channel],
  /// the channel fastest), read only with eval_channels: one lookup interpolates them all.
  Warp2D(uint32_t width, uint32_t height, uint32_t channels, std::vector<float> data,
         std::array<std::vector<float>, D> params);

  /// Warp a uniform point u ∈ [0,1]² to the distribution; returns (position, density).
  std::pair<Vec2, float> sample(Vec2 u, const float* param) const;
  /// Inverse of sample(): (uniform point, density at pos).
  std::pair<Vec2, float> invert(Vec2 pos, const float* param) const;
  /// Bilinear value at pos (the normalised density for a Distribution).
  float eval(Vec2 pos, const float* param) const;

  /// For D ≥ 1: eval at pos for several values of the last parameter, sharing the other
  /// parameters (param_first: D−1 values). Same result as eval() for each.
  void eval_last(Vec2 pos, const float* param_first, std::span<const float> last,
                 std::span<float> out) const
    requires(D >= 1);
  /// A table of channels: every channel's bilinear value at pos (out.size() ≥ channels()), as
  /// eval() would give for each channel stored as a table of its own.
  void eval_channels(Vec2 pos, const float* param, std::span<float> out) const;
  uint32_t channels() const { return channels_; }
  /// For D ≥ 1: eval at pos at every grid value of the last parameter (out.size() == its size).
  void eval_last_nodes(Vec2 pos, const float* param_first, std::span<float> out) const
    requires(D >= 1);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  const std::vector<float>& data() const { return data_; }
  const std::vector<float>& param_values(int d) const { return params_[d]; }
  size_t memory_bytes() const;

 private:
  struct ParamPos {
    size_t slice = 0;               ///< index of the lower-corner slice
    std::array<float, D> w0{}, w1{};  ///< interpolation weights per parameter
  };
  ParamPos locate(const float* param) const;
  /// Check the grid and the parameters, set the patch sizes, indices and strides; the slices.
  size_t set_up_grid();
  /// eval_last / eval_last_nodes: out[k] for k < count, the last parameter between its nodes
  /// i and i + 1 at weight t as bracket(k, i, t) sets them (called only with ≥ 2 nodes).
  template <class Bracket>
  void eval_last_each(Vec2 pos, const float* param_first, size_t count, float* out, Bracket bracket) const;
  /// Interpolate array p (slices of slice_len values) over the parameters, at element index.
  template <int K>
  [[gnu::always_inline]] inline float lookup(const float* p, size_t slice_len,
                                             const ParamPos& pp) const {
    if constexpr (K <= 0) {  // K < 0: in Warp2D<0>, members never called (clang instantiates them)
      return p[pp.slice * slice_len];
    } else {
      float v0 = lookup<K - 1>(p, slice_len, pp);
      float v1 = lookup<K - 1>(p + param_step_[K - 1] * slice_len, slice_len, pp);
      return v0 * pp.w0[K - 1] + v1 * pp.w1[K - 1];
    }
  }
  float data_at(const float* base, size_t index, size_t slice_len, const ParamPos& pp) const {
    return lookup<D>(base + index, slice_len, pp);
  }
  /// data_ at the four nodes of the cell whose first node is `off`: (v00, v10, v01, v11).
  std::array<float, 4> corners(size_t off, size_t slice_len, const ParamPos& pp) const {
    const float* d = data_.data();
    return {data_at(d, off, slice_len, pp), data_at(d, off + 1, slice_len, pp),
            data_at(d, off + width_, slice_len, pp), data_at(d, off + width_ + 1, slice_len, pp)};
  }

  uint32_t width_ = 0, height_ = 0, channels_ = 1;
  float inv_patch_x_ = 0, inv_patch_y_ = 0, patch_x_ = 0, patch_y_ = 0;
  std::array<std::vector<float>, D> params_;
  std::array<IntervalIndex, D> index_;  ///< O(1) find_interval over each parameter's values
  std::array<size_t, D> param_step_{};  ///< stride of each parameter, in slices (0 if size 1)
  std::vector<float> data_, marginal_cdf_, conditional_cdf_;
};

extern template class Warp2D<0>;
extern template class Warp2D<2>;
extern template class Warp2D<3>;

}  // namespace facet
