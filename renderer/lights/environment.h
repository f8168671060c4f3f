// Environment lights: radiance arriving from infinitely far away along a direction. Constant
// (a spectrum, sampled uniformly over the sphere), and a lat-long RGB map — read from an image
// file through read_image, or the procedural studio (studio.h) — importance-sampled by
// luminance·sin θ. Map texels are RGB turned into spectra by the smooth, linear basis of
// brdf/spectrum.h (rgb_basis, which keeps gray exactly flat) times D65 normalised to Y = 1,
// so a white texel of value v is D65 of luminance v.
// Directions: world space, y up. A map's column is φ = atan2(−z, x) ∈ [0, 2π) (plus the
// rotation about y), its row θ = acos(y) from the top.
#pragma once

#include <array>
#include <memory>
#include <vector>
#include <string>

#include "brdf/vec.h"
#include "renderer/image/image.h"
#include "renderer/lights/distribution.h"
#include "renderer/spectrum/spectrum_curve.h"
#include "renderer/spectrum/wavelengths.h"

namespace facet::render {

struct EnvSample {
  Vec3 dir;       ///< world direction towards the environment
  float pdf = 0;  ///< solid-angle density; 0: failed
};

class Environment {
 public:
  virtual ~Environment() = default;
  /// Radiance arriving from direction `dir` (unit, pointing away from the scene).
  virtual void eval(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const = 0;
  virtual EnvSample sample(Vec2 u) const = 0;
  virtual float pdf(const Vec3& dir) const = 0;
  /// sample() and eval() of the sampled direction in one go (maps skip a direction → texel
  /// conversion).
  virtual EnvSample sample_eval(Vec2 u, const SampledSpectrum& lambda, SampledSpectrum& out) const {
    EnvSample s = sample(u);
    if (s.pdf > 0) eval(s.dir, lambda, out);
    return s;
  }
  /// eval() and pdf() of one direction in one go; returns the pdf.
  virtual float eval_pdf(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const {
    eval(dir, lambda, out);
    return pdf(dir);
  }
};

class ConstantEnvironment final : public Environment {
 public:
  explicit ConstantEnvironment(Spectrum radiance) : radiance_(std::move(radiance)) {}
  void eval(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const override;
  EnvSample sample(Vec2 u) const override;
  float pdf(const Vec3& dir) const override;

 private:
  Spectrum radiance_;
};

class LatLongEnvironment final : public Environment {
 public:
  /// image: linear RGB (≥ 0, finite; errors name `source`); scale multiplies it;
  /// rotate_deg turns it about the y axis.
  LatLongEnvironment(Image image, float scale, float rotate_deg, const std::string& source);
  void eval(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const override;
  EnvSample sample(Vec2 u) const override;
  float pdf(const Vec3& dir) const override;
  EnvSample sample_eval(Vec2 u, const SampledSpectrum& lambda, SampledSpectrum& out) const override;
  float eval_pdf(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const override;
  const Image& image() const { return image_; }

 private:
  Vec2 to_uv(const Vec3& dir) const;
  void texel_radiance(int x, int y, const SampledSpectrum& lambda, SampledSpectrum& out) const;
  Vec3 from_uv(Vec2 uv) const;
  Image image_;
  float scale_, rotate_;
  Distribution2D dist_;
  // D65 (Y = 1) times each rgb_basis curve, tabulated at 1 nm over [300, 1000] nm.
  std::vector<std::array<float, 3>> basis_;
  std::vector<float> d65_;   ///< D65 (Y = 1) at 1 nm over [300, 1000] nm
  std::vector<float> gray_;  ///< the texel values when every texel is gray (r = g = b)
};

/// Lat-long map from a file (EXR, HDR, PNG, ... through OpenImageIO).
std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg);

}  // namespace facet::render
