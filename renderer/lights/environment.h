// Environment lights: radiance arriving from infinitely far away along a direction. Constant
// (a spectrum, sampled uniformly over the sphere), and a lat-long RGB map — read from an image
// file through read_image, or the procedural studio (studio.h) — importance-sampled by
// luminance·sin θ. Map texels are RGB turned into spectra by the smooth, linear basis of
// brdf/spectrum.h (rgb_basis, which keeps gray exactly flat) times D65 normalised to Y = 1,
// so a white texel of value v is D65 of luminance v.
// Directions: world space, y up. A map's column is φ = atan2(−z, x) ∈ [0, 2π) (plus the
// rotation about y), its row θ = acos(y) from the top.
#pragma once

#include <memory>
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
  const Image& image() const { return image_; }

 private:
  Vec2 to_uv(const Vec3& dir) const;
  Vec3 from_uv(Vec2 uv) const;
  Image image_;
  float scale_, rotate_;
  Distribution2D dist_;
  Spectrum d65_;
};

/// Lat-long map from a file (EXR, HDR, PNG, ... through OpenImageIO).
std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg);

}  // namespace facet::render
