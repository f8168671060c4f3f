// CIE 1931 2° colour-matching functions x̄, ȳ, z̄ and the CIE standard illuminant D65, tabulated
// at 5 nm over 360–830 nm (values in cie_tables.cpp, source named there) and interpolated
// linearly in between; zero outside the table.
#pragma once

namespace facet::render::cie {

constexpr int kSamples = 95;
constexpr float kLambdaMin = 360.f, kLambdaMax = 830.f, kStep = 5.f;

extern const float kXBar[kSamples];
extern const float kYBar[kSamples];
extern const float kZBar[kSamples];
extern const float kD65[kSamples];

struct Xyz {
  float x = 0, y = 0, z = 0;
};

/// (x̄, ȳ, z̄)(λ), linear between the 5 nm samples, zero outside [360, 830]. Inline: the film
/// evaluates it for every wavelength of every sample.
inline Xyz cmf(float lambda) {
  if (!(lambda >= kLambdaMin && lambda <= kLambdaMax)) return {};  // also NaN
  float x = (lambda - kLambdaMin) / kStep;
  int i = static_cast<int>(x);
  if (i >= kSamples - 1) i = kSamples - 2;
  float t = x - static_cast<float>(i);
  return {(1 - t) * kXBar[i] + t * kXBar[i + 1], (1 - t) * kYBar[i] + t * kYBar[i + 1],
          (1 - t) * kZBar[i] + t * kZBar[i + 1]};
}
/// D65 relative spectral power (100 at 560 nm), linear between samples, zero outside.
float d65(float lambda);

/// ∫ȳ(λ) dλ of the interpolated table (≈ 106.857; REFERENCES.md §6 gives 106.856895): the
/// normalisation that makes an equal-energy spectrum of value 1 have luminance Y = 1.
double y_integral();
/// ∫ȳ(λ)·D65(λ) dλ of the interpolated tables, so that D65 / (this / y_integral) has Y = 1.
double y_d65_integral();

}  // namespace facet::render::cie
