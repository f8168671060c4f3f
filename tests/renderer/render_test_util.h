// Helpers for the renderer tests: scenes from inline JSON (written to a scratch folder, so
// that relative paths resolve there), the expected sRGB colour of a spectrum, and the
// per-pixel Z statistics of an image against a reference value or image (after Mitsuba 3's
// src/render/tests/test_renders.py) with a Šidák-corrected threshold.
#pragma once

#include <cmath>
#include <fstream>
#include <string>

#include "renderer/render.h"
#include "renderer/spectrum/color.h"
#include "support/test_paths.h"

namespace facet::test {

inline std::string write_scene(const std::string& dir, const std::string& name, const std::string& json) {
  std::string path = dir + "/" + name;
  std::ofstream(path) << json;
  return path;
}

/// Render options for tests: no progress bar.
inline render::RenderOptions quiet(int threads = -1, int tile_size = 16) {
  render::RenderOptions o;
  o.progress = false;
  o.threads = threads;
  o.tile_size = tile_size;
  return o;
}

/// Scene overrides: spp, seed (0: the file's), square resolution (0: the file's).
inline render::SceneOptions overrides(int spp, uint64_t seed = 0, int size = 0) {
  render::SceneOptions o;
  o.spp = spp;
  if (seed) o.seed = seed;
  if (size) o.width = o.height = size;
  return o;
}

/// Two-sided normal quantile z with P(|N(0,1)| > z) = alpha, by bisection on erfc.
inline double normal_two_sided_quantile(double alpha) {
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Per-test significance for m independent tests sharing an overall level alpha (Šidák).
inline double sidak(double alpha, double m) { return -std::expm1(std::log1p(-alpha) / m); }

struct ZStats {
  double max_abs_z = 0;
  int worst_pixel = -1, worst_channel = -1;
  double threshold = 0;
  bool passed() const { return max_abs_z <= threshold; }
};

/// Z of every pixel channel of `a` (variance image va, na samples) against `b` (vb, nb);
/// pass nb = 0 for an exact reference (b's variance is then ignored). sigma_floor keeps
/// noiseless pixels from dividing by zero.
inline ZStats z_test(const render::Image& a, const render::Image& va, int na, const render::Image& b,
                     const render::Image& vb, int nb, double alpha, double sigma_floor = 1e-6) {
  ZStats s;
  size_t m = a.pixels.size();
  s.threshold = normal_two_sided_quantile(sidak(alpha, double(m)));
  for (size_t i = 0; i < m; ++i) {
    double var = va.pixels[i] / na + (nb > 0 ? vb.pixels[i] / nb : 0.0);
    double z = (a.pixels[i] - b.pixels[i]) / std::max(std::sqrt(var), sigma_floor);
    if (std::abs(z) > s.max_abs_z) {
      s.max_abs_z = std::abs(z);
      s.worst_pixel = int(i / a.channels);
      s.worst_channel = int(i % a.channels);
    }
  }
  return s;
}

/// Z of every pixel channel of `a` against a constant expected colour, with the per-sample
/// variance pooled over the whole image per channel. For scenes whose pixels all estimate the
/// same value with (nearly) the same distribution — furnaces, closed forms — the pooled
/// variance is far more reliable than each pixel's own estimate, which is small exactly when
/// a skewed estimator happened to miss its rare large samples (and would then inflate |Z|).
inline ZStats z_test_pooled(const render::Image& a, const render::Image& va, int na, const render::Rgb& expected,
                            double alpha) {
  ZStats s;
  size_t n = a.pixel_count();
  s.threshold = normal_two_sided_quantile(sidak(alpha, double(n * 3)));
  for (int k = 0; k < 3; ++k) {
    double pooled = 0;
    for (size_t p = 0; p < n; ++p) pooled += va.pixels[3 * p + k];
    pooled /= double(n);
    double sigma = std::max(std::sqrt(pooled / na), 1e-9);
    for (size_t p = 0; p < n; ++p) {
      double z = std::abs(a.pixels[3 * p + k] - expected[k]) / sigma;
      if (z > s.max_abs_z) {
        s.max_abs_z = z;
        s.worst_pixel = int(p);
        s.worst_channel = k;
      }
    }
  }
  return s;
}

/// Z-test of block means: the mean of `a` (na samples per pixel) over each block×block tile
/// against the same mean of `b` (nb), with σ² per pixel from `var` (the per-sample variance
/// of the estimator both share). A block mean averages block² independent pixels, so it is
/// much closer to normal than a single pixel at low spp, and a systematic difference adds up
/// over the block while the noise averages out.
inline ZStats z_test_blocks(const render::Image& a, int na, const render::Image& b, int nb, const render::Image& var,
                            int block, double alpha) {
  ZStats s;
  int bx = a.width / block, by = a.height / block;
  s.threshold = normal_two_sided_quantile(sidak(alpha, double(bx) * by * 3));
  for (int j = 0; j < by; ++j)
    for (int i = 0; i < bx; ++i)
      for (int k = 0; k < 3; ++k) {
        double da = 0, db = 0, v = 0;
        for (int y = j * block; y < (j + 1) * block; ++y)
          for (int x = i * block; x < (i + 1) * block; ++x) {
            da += a.at(x, y)[k];
            db += b.at(x, y)[k];
            v += var.at(x, y)[k];
          }
        double n = double(block) * block;
        double sigma = std::sqrt(v / (n * n) * (1.0 / na + 1.0 / nb));
        double z = std::abs(da - db) / n / std::max(sigma, 1e-9);
        if (z > s.max_abs_z) {
          s.max_abs_z = z;
          s.worst_pixel = j * bx + i;
          s.worst_channel = k;
        }
      }
  return s;
}

/// An image filled with one colour, and a zero image (exact references).
inline render::Image constant_image(int w, int h, const render::Rgb& c) {
  render::Image img(w, h, 3);
  for (size_t p = 0; p < img.pixel_count(); ++p)
    for (int k = 0; k < 3; ++k) img.pixels[3 * p + k] = c[k];
  return img;
}

}  // namespace facet::test
