// Spectral samples to sRGB (see spectral_film.h).
#include "renderer/film/spectral_film.h"

#include "renderer/spectrum/cie.h"

namespace facet::render {

Rgb sample_to_srgb(const SampledSpectrum& radiance, const SampledSpectrum& lambda, const SampledSpectrum& pdf) {
  static const float inv_y = float(1.0 / cie::y_integral());
  float x = 0, y = 0, z = 0;
  for (int k = 0; k < kWavelengths; ++k) {
    if (!(pdf[k] > 0)) continue;
    cie::Xyz c = cie::cmf(lambda[k]);
    float w = radiance[k] / pdf[k];
    x += c.x * w;
    y += c.y * w;
    z += c.z * w;
  }
  float s = inv_y / kWavelengths;
  return xyz_to_linear_srgb(x * s, y * s, z * s);
}

}  // namespace facet::render
