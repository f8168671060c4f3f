// Area emitters (see area_light.h).
#include "renderer/lights/area_light.h"

#include <cmath>

namespace facet::render {

AreaLight::AreaLight(const TriangleMesh* mesh, Spectrum radiance, bool two_sided)
    : mesh_(mesh), radiance_(std::move(radiance)), two_sided_(two_sided) {
  std::vector<double> areas(mesh->triangle_count());
  double total = 0;
  for (size_t t = 0; t < areas.size(); ++t) total += areas[t] = mesh->triangle_area(t);
  total_area_ = float(total);
  triangles_ = Distribution1D(std::move(areas));
}

AreaLightSample AreaLight::sample(float u_tri, Vec2 u) const {
  size_t tri = triangles_.sample_discrete(u_tri);
  const auto& m = *mesh_;
  const Vec3& a = m.positions[m.indices[3 * tri]];
  const Vec3& b = m.positions[m.indices[3 * tri + 1]];
  const Vec3& c = m.positions[m.indices[3 * tri + 2]];
  // Uniform point in the triangle (square-root parameterisation).
  float su = std::sqrt(u.x);
  float b0 = 1 - su, b1 = u.y * su;
  AreaLightSample s;
  s.p = a * b0 + b * b1 + c * (1 - b0 - b1);
  Vec3 ng = normalize(cross(b - a, c - a));
  if (!m.normals.empty()) {
    Vec3 ns = m.normals[m.indices[3 * tri]] + m.normals[m.indices[3 * tri + 1]] + m.normals[m.indices[3 * tri + 2]];
    if (dot(ns, ng) < 0) ng = -ng;
  }
  s.n = ng;
  s.pdf_area = pdf_area();
  return s;
}

void AreaLight::eval(const Vec3& n, const Vec3& w, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  bool front = dot(n, w) > 0;
  for (int k = 0; k < kWavelengths; ++k) out[k] = (front || two_sided_) ? radiance_(lambda[k]) : 0.f;
}

float AreaLight::power() const { return radiance_.luminance() * total_area_ * kPi * (two_sided_ ? 2.f : 1.f); }

}  // namespace facet::render
