// Default implementations of the BRDF interface (see brdf.h).
#include "brdf/brdf.h"

#include <cmath>

#include "brdf/spectrum.h"
#include "brdf/util/error.h"

namespace facet {

void Brdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  eval(wi, wo, bands(), out);
}

float Brdf::eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> f) const {
  eval(wi, wo, lambda, f);
  return pdf(wi, wo);
}

BrdfSample Brdf::sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda, std::span<float> f) const {
  BrdfSample s = sample(wi, u);
  if (s.pdf > 0) eval(wi, s.wo, lambda, f);
  return s;
}

float eval_at(const Brdf& brdf, const Vec3& wi, const Vec3& wo, float lambda) {
  float out = 0;
  brdf.eval(wi, wo, std::span<const float>(&lambda, 1), std::span<float>(&out, 1));
  return out;
}

WavelengthRange wavelength_range(const Brdf& brdf) {
  auto bands = brdf.bands();
  if (brdf.band_kind() == BandKind::Rgb)
    return {kRgbLambdaMin, kRgbLambdaMax,
            str("[", kRgbLambdaMin, ", ", kRgbLambdaMax, "] nm (RGB data: where its channels are upsampled to spectra)")};
  if (bands.empty()) return {0.f, INFINITY, "every wavelength > 0 nm"};
  return {bands.front(), bands.back(),
          str("[", bands.front(), ", ", bands.back(), "] nm (its ", bands.size(), " bands; nothing is extrapolated)")};
}

void check_wavelengths(const Brdf& brdf, std::span<const float> lambda, const std::string& source,
                       const std::string& option) {
  const WavelengthRange range = wavelength_range(brdf);
  for (float l : lambda) {
    if (!std::isfinite(l) || !(l > 0.f))
      fail(option, " ", l, ": not a wavelength (expected a finite number of nm > 0); ", source, " covers ", range.what);
    if (l < range.lo || l > range.hi) fail(option, " ", l, " nm: outside what ", source, " covers, ", range.what);
  }
}

}  // namespace facet
