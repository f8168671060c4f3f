// Area emitters: a shape whose surface emits a spectral radiance (the same in every
// direction) on the side its normals face, or on both sides. Sampled uniformly by area
// (triangles chosen by area, then uniformly within), densities converted to solid angle.
#pragma once

#include "renderer/geometry/mesh.h"
#include "renderer/lights/distribution.h"
#include "renderer/spectrum/spectrum_curve.h"
#include "renderer/spectrum/wavelengths.h"

namespace facet::render {

struct AreaLightSample {
  Vec3 p;         ///< point on the light
  Vec3 n;         ///< its geometric normal
  float pdf_area = 0;
};

class AreaLight {
 public:
  AreaLight(const TriangleMesh* mesh, Spectrum radiance, bool two_sided);
  AreaLightSample sample(float u_tri, Vec2 u) const;
  float pdf_area() const { return total_area_ > 0 ? 1.f / total_area_ : 0.f; }
  /// Emitted radiance towards direction w (unit, leaving the light) from a point with
  /// geometric normal n; zero behind a one-sided emitter.
  void eval(const Vec3& n, const Vec3& w, const SampledSpectrum& lambda, SampledSpectrum& out) const;
  float area() const { return total_area_; }
  /// Rough power (luminance × area × π × sides), for choosing between lights.
  float power() const;

 private:
  const TriangleMesh* mesh_;
  Spectrum radiance_;
  bool two_sided_;
  Distribution1D triangles_;
  float total_area_ = 0;
};

}  // namespace facet::render
