// Spectral samples to sRGB (see spectral_film.h).
#include "renderer/film/spectral_film.h"

#include "renderer/spectrum/cie.h"

namespace facet::render {

namespace {
const float kInvYIntegral = float(1.0 / cie::y_integral());
}  // namespace

Rgb sample_to_srgb(const SampledSpectrum& radiance, const SampledSpectrum& lambda, const SampledSpectrum& pdf) {
  float x = 0, y = 0, z = 0;
  for (int k = 0; k < kWavelengths; ++k) {
    float w = pdf[k] > 0 ? radiance[k] / pdf[k] : 0.f;  // a zero-density wavelength adds nothing
    cie::Xyz c = cie::cmf(lambda[k]);
    x += c.x * w;
    y += c.y * w;
    z += c.z * w;
  }
  float s = kInvYIntegral / kWavelengths;
  return xyz_to_linear_srgb(x * s, y * s, z * s);
}

}  // namespace facet::render
