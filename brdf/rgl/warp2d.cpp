// Conditioned piecewise-bilinear 2-D tables and warps (powitacq's / Mitsuba 3's Marginal2D);
// see warp2d.h for the algorithm and the deviations.
#include "brdf/rgl/warp2d.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet {

namespace {

constexpr float kOneMinusEpsilon = 0.999999940395355225f;  // largest float below 1

/// Lower node of the grid cell holding x (in node units), clamped to [0, n−2]; NaN → 0.
inline uint32_t cell(float x, uint32_t n) {
  if (!(x > 0.f)) return 0;
  if (x >= float(n - 2)) return n - 2;
  return static_cast<uint32_t>(x);
}

/// t ∈ [0,1] where the integral of a density linear from a (at 0) to b (at 1) reaches u:
/// a·t + (b − a)·t²/2 = u (the quadratic formula, or u/mean for a near-constant density).
inline float invert_linear(float u, float a, float b) {
  bool is_const = std::abs(a - b) < 1e-4f * (a + b);
  if (is_const) return a + b > 0 ? 2.f * u / (a + b) : 0.f;
  float disc = std::max(0.f, a * a - 2.f * u * (a - b));
  return (a - std::sqrt(disc)) / (a - b);
}

}  // namespace

template <int D>
size_t Warp2D<D>::set_up_grid() {
  if (width_ < 2 || height_ < 2) fail("Warp2D: a table needs at least 2x2 nodes");
  inv_patch_x_ = float(width_ - 1);
  inv_patch_y_ = float(height_ - 1);
  patch_x_ = 1.f / inv_patch_x_;
  patch_y_ = 1.f / inv_patch_y_;
  size_t slices = 1;
  for (int d = D - 1; d >= 0; --d) {
    if (params_[d].empty()) fail("Warp2D: parameter ", d, " has no values");
    for (size_t k = 1; k < params_[d].size(); ++k)
      if (!(params_[d][k] >= params_[d][k - 1])) fail("Warp2D: parameter ", d, " values are not ascending");
    index_[d] = IntervalIndex(params_[d]);
    param_step_[d] = params_[d].size() > 1 ? slices : 0;
    slices *= params_[d].size();
  }
  return slices;
}

template <int D>
Warp2D<D>::Warp2D(uint32_t width, uint32_t height, std::vector<float> data,
                  std::array<std::vector<float>, D> params, Kind kind)
    : width_(width), height_(height), params_(std::move(params)) {
  const size_t slices = set_up_grid();
  const size_t n = size_t(width) * height;
  if (data.size() != slices * n) fail("Warp2D: expected ", slices * n, " values, got ", data.size());
  data_ = std::move(data);
  if (kind == Kind::Table) return;

  marginal_cdf_.resize(slices * height);
  conditional_cdf_.resize(slices * n);
  for (size_t s = 0; s < slices; ++s) {
    float* d = data_.data() + s * n;
    float* cond = conditional_cdf_.data() + s * n;
    float* marg = marginal_cdf_.data() + s * height;
    for (int attempt = 0; attempt < 2; ++attempt) {
      for (uint32_t y = 0; y < height; ++y) {  // conditional CDF along each row
        double sum = 0;
        size_t i = size_t(y) * width;
        cond[i] = 0.f;
        for (uint32_t x = 0; x + 1 < width; ++x, ++i) {
          sum += 0.5 * (double(d[i]) + double(d[i + 1]));
          cond[i + 1] = float(sum);
        }
      }
      marg[0] = 0.f;  // marginal CDF over rows, from the row integrals
      double sum = 0;
      for (uint32_t y = 0; y + 1 < height; ++y) {
        sum += 0.5 * (double(cond[(y + 1) * size_t(width) - 1]) +
                      double(cond[(y + 2) * size_t(width) - 1]));
        marg[y + 1] = float(sum);
      }
      float total = marg[height - 1];
      if (total > 0.f && std::isfinite(total)) break;
      std::fill(d, d + n, 1.f);  // nothing to sample: use the uniform distribution instead
    }
    float norm = 1.f / marg[height - 1];
    for (size_t i = 0; i < n; ++i) {
      cond[i] *= norm;
      d[i] *= norm;
    }
    for (uint32_t y = 0; y < height; ++y) marg[y] *= norm;
  }
}

template <int D>
Warp2D<D>::Warp2D(uint32_t width, uint32_t height, uint32_t channels, std::vector<float> data,
                  std::array<std::vector<float>, D> params)
    : width_(width), height_(height), channels_(channels), params_(std::move(params)) {
  if (channels < 1) fail("Warp2D: a table needs at least one channel");
  const size_t want = set_up_grid() * width * height * channels;
  if (data.size() != want) fail("Warp2D: expected ", want, " values, got ", data.size());
  data_ = std::move(data);
}

template <int D>
void Warp2D<D>::eval_channels(Vec2 pos, const float* param, std::span<float> out) const {
  const ParamPos pp = locate(param);
  const size_t n = size_t(width_) * height_, c = channels_;
  const float x = pos.x * inv_patch_x_, y = pos.y * inv_patch_y_;
  const uint32_t ix = cell(x, width_), iy = cell(y, height_);
  const float w1x = x - float(ix), w1y = y - float(iy), w0x = 1.f - w1x, w0y = 1.f - w1y;
  const size_t off = size_t(iy) * width_ + ix;
  const size_t node[4] = {off, off + 1, off + width_, off + width_ + 1};
  const float wxy[4] = {w0y * w0x, w0y * w1x, w1y * w0x, w1y * w1x};
  std::fill_n(out.data(), c, 0.f);
  for (uint32_t corner = 0; corner < (1u << D); ++corner) {
    size_t slice = pp.slice;
    float w = 1.f;
    for (int d = 0; d < D; ++d) {
      const bool up = corner >> d & 1;
      if (up) slice += param_step_[d];
      w *= up ? pp.w1[d] : pp.w0[d];
    }
    if (w == 0.f) continue;  // a parameter at a node (or one value): the slice beyond it adds nothing
    for (int q = 0; q < 4; ++q) {
      const float* v = data_.data() + (slice * n + node[q]) * c;
      const float wq = w * wxy[q];
      for (size_t k = 0; k < c; ++k) out[k] += wq * v[k];
    }
  }
}

template <int D>
typename Warp2D<D>::ParamPos Warp2D<D>::locate(const float* param) const {
  ParamPos pp;
  for (int d = 0; d < D; ++d) {
    const std::vector<float>& v = params_[d];
    uint32_t n = static_cast<uint32_t>(v.size());
    if (n == 1) {
      pp.w0[d] = 1.f;
      pp.w1[d] = 0.f;
      continue;
    }
    float x = param[d];
    uint32_t i = index_[d].interval(x);
    float t = (x - v[i]) / (v[i + 1] - v[i]);
    t = t > 0.f ? std::min(t, 1.f) : 0.f;  // clamp to the ends (and NaN → the first value)
    pp.w1[d] = t;
    pp.w0[d] = 1.f - t;
    pp.slice += param_step_[d] * i;
  }
  return pp;
}

template <int D>
std::pair<Vec2, float> Warp2D<D>::sample(Vec2 u, const float* param) const {
  u.x = std::clamp(u.x, 1.f - kOneMinusEpsilon, kOneMinusEpsilon);
  u.y = std::clamp(u.y, 1.f - kOneMinusEpsilon, kOneMinusEpsilon);
  if (!(u.x == u.x)) u.x = 0.5f;  // NaN input
  if (!(u.y == u.y)) u.y = 0.5f;
  ParamPos pp = locate(param);
  const size_t n = size_t(width_) * height_;

  // Row first, from the marginal CDF.
  auto marginal = [&](uint32_t y) { return data_at(marginal_cdf_.data(), y, height_, pp); };
  uint32_t row = find_interval(height_, [&](uint32_t y) { return marginal(y) < u.y; });
  u.y -= marginal(row);
  size_t row_off = size_t(row) * width_;
  float r0 = data_at(conditional_cdf_.data(), row_off + width_ - 1, n, pp);
  float r1 = data_at(conditional_cdf_.data(), row_off + 2 * size_t(width_) - 1, n, pp);
  u.y = invert_linear(u.y, r0, r1);

  // Then the column, from the conditional CDF interpolated between the two rows.
  u.x *= (1.f - u.y) * r0 + u.y * r1;
  auto conditional = [&](uint32_t x) {
    float v0 = data_at(conditional_cdf_.data(), row_off + x, n, pp);
    float v1 = data_at(conditional_cdf_.data(), row_off + width_ + x, n, pp);
    return (1.f - u.y) * v0 + u.y * v1;
  };
  uint32_t col = find_interval(width_, [&](uint32_t x) { return conditional(x) < u.x; });
  u.x -= conditional(col);
  size_t off = row_off + col;
  auto [v00, v10, v01, v11] = corners(off, n, pp);
  float c0 = (1.f - u.y) * v00 + u.y * v01, c1 = (1.f - u.y) * v10 + u.y * v11;
  u.x = invert_linear(u.x, c0, c1);
  Vec2 pos{(float(col) + u.x) * patch_x_, (float(row) + u.y) * patch_y_};
  float pdf = ((1.f - u.x) * c0 + u.x * c1) * (inv_patch_x_ * inv_patch_y_);
  return {pos, pdf};
}

template <int D>
std::pair<Vec2, float> Warp2D<D>::invert(Vec2 pos, const float* param) const {
  ParamPos pp = locate(param);
  const size_t n = size_t(width_) * height_;
  float x = pos.x * inv_patch_x_, y = pos.y * inv_patch_y_;
  uint32_t ix = cell(x, width_), iy = cell(y, height_);
  x -= float(ix);
  y -= float(iy);
  size_t off = size_t(iy) * width_ + ix;
  auto [v00, v10, v01, v11] = corners(off, n, pp);
  float c0 = (1.f - y) * v00 + y * v01, c1 = (1.f - y) * v10 + y * v11;
  float pdf = (1.f - x) * c0 + x * c1;

  // x: mass of the row-interpolated density up to x, plus the conditional CDF before the cell,
  // over the row integral.
  float ux = x * (c0 + 0.5f * x * (c1 - c0));
  float cv0 = data_at(conditional_cdf_.data(), off, n, pp);
  float cv1 = data_at(conditional_cdf_.data(), off + width_, n, pp);
  ux += (1.f - y) * cv0 + y * cv1;
  size_t row_off = size_t(iy) * width_;
  float r0 = data_at(conditional_cdf_.data(), row_off + width_ - 1, n, pp);
  float r1 = data_at(conditional_cdf_.data(), row_off + 2 * size_t(width_) - 1, n, pp);
  float row_mass = (1.f - y) * r0 + y * r1;
  ux = row_mass > 0.f ? ux / row_mass : 0.f;

  // y: mass of the linear row density up to y, plus the marginal CDF before the cell.
  float uy = y * (r0 + 0.5f * y * (r1 - r0));
  uy += data_at(marginal_cdf_.data(), iy, height_, pp);
  return {{ux, uy}, pdf * (inv_patch_x_ * inv_patch_y_)};
}

template <int D>
float Warp2D<D>::eval(Vec2 pos, const float* param) const {
  ParamPos pp = locate(param);
  const size_t n = size_t(width_) * height_;
  float x = pos.x * inv_patch_x_, y = pos.y * inv_patch_y_;
  uint32_t ix = cell(x, width_), iy = cell(y, height_);
  float w1x = x - float(ix), w1y = y - float(iy), w0x = 1.f - w1x, w0y = 1.f - w1y;
  size_t off = size_t(iy) * width_ + ix;
  auto [v00, v10, v01, v11] = corners(off, n, pp);
  float v = w0y * (w0x * v00 + w1x * v10) + w1y * (w0x * v01 + w1x * v11);
  return marginal_cdf_.empty() ? v : v * (inv_patch_x_ * inv_patch_y_);
}

template <int D>
template <class Bracket>
void Warp2D<D>::eval_last_each(Vec2 pos, const float* param_first, size_t count, float* out, Bracket bracket) const {
  std::array<float, D> param{};
  for (int d = 0; d + 1 < D; ++d) param[d] = param_first[d];
  param[D - 1] = params_[D - 1][0];
  ParamPos base = locate(param.data());  // the last parameter contributes nothing here
  const size_t n = size_t(width_) * height_;
  float x = pos.x * inv_patch_x_, y = pos.y * inv_patch_y_;
  uint32_t ix = cell(x, width_), iy = cell(y, height_);
  float w1x = x - float(ix), w1y = y - float(iy), w0x = 1.f - w1x, w0y = 1.f - w1y;
  size_t off = size_t(iy) * width_ + ix;
  const bool several = params_[D - 1].size() > 1;
  float scale = marginal_cdf_.empty() ? 1.f : inv_patch_x_ * inv_patch_y_;
  // In chunks of up to 8 values of the last parameter: first every chunk's positions, and a
  // prefetch of the two table rows of each of its 2^D slices, then the interpolation. A large
  // table (a spectral file: 195 bands, 100 MB) misses the cache on nearly every one of these
  // 2^(D+1)·count rows; requested together, the misses overlap instead of queuing behind the
  // arithmetic of the values before them.
  constexpr size_t kChunk = 8;
  ParamPos pps[kChunk];
  for (size_t k0 = 0; k0 < count; k0 += kChunk) {
    const size_t m = std::min(kChunk, count - k0);
    for (size_t j = 0; j < m; ++j) {
      ParamPos& pp = pps[j];
      pp = base;
      if (several) {
        uint32_t i;
        float t;
        bracket(k0 + j, i, t);
        pp.w1[D - 1] = t;
        pp.w0[D - 1] = 1.f - t;
        pp.slice += param_step_[D - 1] * i;
      }
      for (uint32_t c = 0; c < (1u << D); ++c) {
        size_t slice = pp.slice;
        for (int d = 0; d < D; ++d)
          if (c >> d & 1) slice += param_step_[d];
        const float* row = data_.data() + slice * n + off;
        __builtin_prefetch(row);
        __builtin_prefetch(row + width_);
      }
    }
    for (size_t j = 0; j < m; ++j) {
      auto [v00, v10, v01, v11] = corners(off, n, pps[j]);
      out[k0 + j] = (w0y * (w0x * v00 + w1x * v10) + w1y * (w0x * v01 + w1x * v11)) * scale;
    }
  }
}

template <int D>
void Warp2D<D>::eval_last(Vec2 pos, const float* param_first, std::span<const float> last,
                          std::span<float> out) const
  requires(D >= 1)
{
  const std::vector<float>& v = params_[D - 1];
  eval_last_each(pos, param_first, last.size(), out.data(), [&](size_t k, uint32_t& i, float& t) {
    float l = last[k];
    i = index_[D - 1].interval(l);
    t = (l - v[i]) / (v[i + 1] - v[i]);
    t = t > 0.f ? std::min(t, 1.f) : 0.f;
  });
}

template <int D>
void Warp2D<D>::eval_last_nodes(Vec2 pos, const float* param_first, std::span<float> out) const
  requires(D >= 1)
{
  // At a node of the last parameter its weight is 1 there and 0 at the neighbour (as eval() at
  // the node's value gives), so only the other parameters are interpolated: half the reads of
  // eval_last.
  std::array<float, D> param{};
  for (int d = 0; d + 1 < D; ++d) param[d] = param_first[d];
  param[D - 1] = params_[D - 1][0];
  const ParamPos base = locate(param.data());
  const size_t n = size_t(width_) * height_;
  float x = pos.x * inv_patch_x_, y = pos.y * inv_patch_y_;
  uint32_t ix = cell(x, width_), iy = cell(y, height_);
  float w1x = x - float(ix), w1y = y - float(iy), w0x = 1.f - w1x, w0y = 1.f - w1y;
  const size_t off = size_t(iy) * width_ + ix;
  const float scale = marginal_cdf_.empty() ? 1.f : inv_patch_x_ * inv_patch_y_;
  const float* d = data_.data();
  const size_t count = std::min(params_[D - 1].size(), out.size());
  for (size_t k = 0; k < count; ++k) {
    ParamPos pp = base;
    pp.slice += param_step_[D - 1] * k;
    const float v00 = lookup<D - 1>(d + off, n, pp), v10 = lookup<D - 1>(d + off + 1, n, pp);
    const float v01 = lookup<D - 1>(d + off + width_, n, pp), v11 = lookup<D - 1>(d + off + width_ + 1, n, pp);
    out[k] = (w0y * (w0x * v00 + w1x * v10) + w1y * (w0x * v01 + w1x * v11)) * scale;
  }
}

template <int D>
size_t Warp2D<D>::memory_bytes() const {
  size_t b = (data_.size() + marginal_cdf_.size() + conditional_cdf_.size()) * sizeof(float);
  for (const auto& p : params_) b += p.size() * sizeof(float);
  return b;
}

template class Warp2D<0>;
template class Warp2D<2>;
template class Warp2D<3>;

}  // namespace facet
