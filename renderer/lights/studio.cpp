// Procedural studio environment map (see studio.h).
#include "renderer/lights/studio.h"

#include <algorithm>
#include <cmath>

#include "brdf/vec.h"

namespace facet::render {
namespace {

float smoothstep(float e0, float e1, float x) {
  float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

// A rectangular softbox seen from the origin: centred on direction c, with angular half-sizes
// (half_a, half_b) in radians along the frame's s and t axes, soft edges of width `soft`.
float softbox(const Vec3& d, const Frame& f, float half_a, float half_b, float soft) {
  Vec3 l = f.to_local(d);
  if (l.z <= 0) return 0.f;
  float a = std::atan2(l.x, l.z), b = std::atan2(l.y, l.z);
  return (1 - smoothstep(half_a - soft, half_a + soft, std::abs(a))) *
         (1 - smoothstep(half_b - soft, half_b + soft, std::abs(b)));
}

}  // namespace

Image make_studio_map(const StudioOptions& o) {
  Image img(o.width, o.height, 3);
  Frame key = Frame::from_normal_tangent(normalize(Vec3{0.f, 1.f, 0.35f}), Vec3{1, 0, 0});
  Frame rim_l = Frame::from_normal_tangent(normalize(Vec3{-0.85f, 0.25f, -0.6f}), Vec3{0, 1, 0});
  Frame rim_r = Frame::from_normal_tangent(normalize(Vec3{0.85f, 0.25f, -0.6f}), Vec3{0, 1, 0});
  for (int y = 0; y < o.height; ++y) {
    float theta = kPi * (y + 0.5f) / o.height;
    for (int x = 0; x < o.width; ++x) {
      float phi = 2 * kPi * (x + 0.5f) / o.width;
      Vec3 d{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
      // Gradient: ambient at the zenith, half at the horizon, a fifth below.
      float g = d.y >= 0 ? o.ambient * (0.5f + 0.5f * d.y) : o.ambient * (0.2f + 0.3f * (1 + d.y));
      float v = g + o.key * softbox(d, key, 0.45f, 0.3f, 0.08f) + o.rim * softbox(d, rim_l, 0.5f, 0.12f, 0.05f) +
                o.rim * softbox(d, rim_r, 0.5f, 0.12f, 0.05f);
      float* p = img.at(x, y);
      p[0] = p[1] = p[2] = v;
    }
  }
  return img;
}

}  // namespace facet::render
