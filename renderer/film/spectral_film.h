// Turning the four-wavelength radiance samples of a path into colour (REFERENCES.md §6): XYZ
// = mean over the wavelengths of CMF(λ)·L(λ)/pdf(λ), divided by ∫ȳ, then linear sRGB; and
// the per-pixel accumulators of the film (sums of values and squares, auxiliary sums), and the
// memory a film's render needs.
#pragma once

#include <cstdint>

#include "renderer/spectrum/color.h"
#include "renderer/spectrum/wavelengths.h"

namespace facet::render {

/// Linear sRGB of one path's spectral radiance sample.
Rgb sample_to_srgb(const SampledSpectrum& radiance, const SampledSpectrum& lambda, const SampledSpectrum& pdf);

struct PixelAccumulator {
  double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0};
  double sum_sq_y = 0;  // of the luminance Y (Rec. 709) of each sample: Var Y needs the covariances
  double mask = 0, cos_view = 0, cos_light = 0;
  uint32_t cos_light_count = 0;
};

/// The memory a render of a w × h film holds at its peak: the accumulators above and the
/// result's images (mean, variance, luminance variance, mask, two cosines: 10 floats a pixel),
/// twice over for the copies made to write them. A film is refused up front when this does
/// not fit the memory budget (brdf/util/memory.h).
inline uint64_t film_render_bytes(int64_t width, int64_t height) {
  return uint64_t(width) * uint64_t(height) * (sizeof(PixelAccumulator) + 2 * 10 * sizeof(float));
}

}  // namespace facet::render
