// A spectrum as the scene file gives it — constant, a table, D65, a black body, or a linear-sRGB
// colour upsampled with facet's one RGB basis (rgb_basis of brdf/spectrum.h, the same as RGB
// measured data and environment maps; color.h says why) — evaluated at any wavelength.
// Illuminants are normalised so that `scale` is their luminance Y (∫ȳ·L / ∫ȳ): a D65 or black
// body emitter of scale 1 has the luminance of a constant spectrum of value 1.
#pragma once

#include "brdf/spectrum.h"
#include "renderer/spectrum/color.h"

namespace facet::render {

class Spectrum {
 public:
  Spectrum() = default;
  static Spectrum constant(float value);
  static Spectrum table(SpectrumTable table, float scale = 1.f);
  static Spectrum d65(float scale = 1.f);
  static Spectrum blackbody(float kelvin, float scale = 1.f);
  /// Reflectance of linear-sRGB colour rgb ∈ [0,1]³: r·b_R + g·b_G + b·b_B, in [0, 1] at every
  /// λ (the basis is non-negative and sums to one); under D65 it has the colour rgb.
  static Spectrum rgb_reflectance(const Rgb& rgb);
  /// Emission of linear-sRGB colour rgb (≥ 0): the same combination of the basis times D65
  /// normalised to Y = 1; white (1,1,1) is D65 of luminance 1, and it renders as rgb.
  static Spectrum rgb_illuminant(const Rgb& rgb, float scale = 1.f);

  float operator()(float lambda) const;
  /// Upper bound of the values over [360, 830] nm (for reflectance checks).
  float max_value() const;
  /// Luminance Y (∫ȳ·s / ∫ȳ).
  float luminance() const;
  bool is_black() const { return kind_ == Kind::Constant && scale_ == 0.f; }

 private:
  enum class Kind { Constant, Table, D65, Blackbody, Rgb, RgbD65 };
  Kind kind_ = Kind::Constant;
  float scale_ = 0.f;  ///< the constant value, or the factor applied to the shape
  float kelvin_ = 0.f;
  double norm_ = 1.0;  ///< shape normalisation (D65, black body)
  SpectrumTable table_;
  Rgb rgb_{};  ///< the colour of an Rgb / RgbD65 spectrum
  float upsample(float lambda) const;  ///< Σ rgb_[k]·b_k(λ)
};

}  // namespace facet::render
