// Scene spectra (see spectrum_curve.h).
#include "renderer/spectrum/spectrum_curve.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"
#include "renderer/spectrum/cie.h"

namespace facet::render {

Spectrum Spectrum::constant(float value) {
  Spectrum s;
  s.kind_ = Kind::Constant;
  s.scale_ = value;
  return s;
}

Spectrum Spectrum::table(SpectrumTable table, float scale) {
  Spectrum s;
  s.kind_ = Kind::Table;
  s.table_ = std::move(table);
  s.scale_ = scale;
  return s;
}

Spectrum Spectrum::d65(float scale) {
  Spectrum s;
  s.kind_ = Kind::D65;
  s.scale_ = scale;
  s.norm_ = cie::y_integral() / cie::y_d65_integral();
  return s;
}

Spectrum Spectrum::blackbody(float kelvin, float scale) {
  if (!(kelvin >= 500.f && kelvin <= 1e5f)) fail("blackbody temperature must be in [500, 100000] K, got ", kelvin);
  Spectrum s;
  s.kind_ = Kind::Blackbody;
  s.kelvin_ = kelvin;
  s.scale_ = scale;
  auto y = spectrum_to_xyz([&](float l) { return float(planck(l, kelvin)); })[1];
  s.norm_ = 1.0 / y;
  return s;
}

Spectrum Spectrum::rgb_reflectance(const Rgb& rgb) {
  for (float c : rgb)
    if (!(c >= 0.f && c <= 1.f)) fail("reflectance colour must have components in [0, 1], got ", c);
  Spectrum s;
  s.kind_ = Kind::Rgb;
  s.scale_ = 1.f;
  s.rgb_ = rgb;
  return s;
}

Spectrum Spectrum::rgb_illuminant(const Rgb& rgb, float scale) {
  for (float c : rgb)
    if (!(c >= 0.f && std::isfinite(c))) fail("emission colour must be finite and ≥ 0, got ", c);
  if (rgb[0] == 0.f && rgb[1] == 0.f && rgb[2] == 0.f) return constant(0.f);
  Spectrum s;
  s.kind_ = Kind::RgbD65;
  s.scale_ = scale;
  s.rgb_ = rgb;
  s.norm_ = cie::y_integral() / cie::y_d65_integral();
  return s;
}

float Spectrum::upsample(float lambda) const {
  float b[3];
  rgb_basis(lambda, b);
  return rgb_[0] * b[0] + rgb_[1] * b[1] + rgb_[2] * b[2];
}

float Spectrum::operator()(float lambda) const {
  switch (kind_) {
    case Kind::Constant: return scale_;
    case Kind::Table: return scale_ * table_(lambda);
    case Kind::D65: return float(scale_ * norm_ * cie::d65(lambda));
    case Kind::Blackbody: return float(scale_ * norm_ * planck(lambda, kelvin_));
    case Kind::Rgb: return upsample(lambda);
    case Kind::RgbD65: return float(scale_ * norm_ * upsample(lambda) * cie::d65(lambda));
  }
  return 0.f;
}

float Spectrum::max_value() const {
  float m = 0.f;
  for (float l = cie::kLambdaMin; l <= cie::kLambdaMax; l += 1.f) m = std::max(m, (*this)(l));
  if (kind_ == Kind::Table)
    for (float v : table_.values()) m = std::max(m, scale_ * v);
  return m;
}

float Spectrum::luminance() const {
  return float(spectrum_to_xyz([this](float l) { return (*this)(l); })[1]);
}

}  // namespace facet::render
