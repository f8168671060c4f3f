// Pinhole camera (see camera.h).
#include "renderer/film/camera.h"

#include <cmath>

namespace facet::render {

PinholeCamera::PinholeCamera(const Camera& c, int width, int height)
    : origin_(c.position), width_(width), height_(height) {
  forward_ = normalize(c.look_at - c.position);
  right_ = normalize(cross(forward_, c.up));
  up_ = cross(right_, forward_);
  tan_half_ = std::tan(0.5f * c.fov_deg * kPi / 180.f);
  aspect_ = float(width) / float(height);
  sx_scale_ = 2.f * tan_half_ * aspect_ / float(width);
  sy_scale_ = 2.f * tan_half_ / float(height);
}

Vec3 PinholeCamera::direction(float px, float py) const {
  float sx = px * sx_scale_ - tan_half_ * aspect_;
  float sy = tan_half_ - py * sy_scale_;
  return normalize(forward_ + right_ * sx + up_ * sy);
}

}  // namespace facet::render
