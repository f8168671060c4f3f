// Pinhole perspective camera: position, look-at point, up vector and vertical field of view;
// rays through a point of the image plane given in pixel coordinates (x right, y down).
#pragma once

#include "renderer/scene/scene.h"

namespace facet::render {

class PinholeCamera {
 public:
  PinholeCamera(const Camera& c, int width, int height);
  /// Unit direction through film position (px, py) ∈ [0, width) × [0, height).
  Vec3 direction(float px, float py) const;
  Vec3 origin() const { return origin_; }

 private:
  Vec3 origin_, forward_, right_, up_;
  float tan_half_, aspect_;
  int width_, height_;
  float sx_scale_, sy_scale_;  ///< film position → image-plane offset: 2·tan(fov/2)·aspect/width, 2·tan(fov/2)/height
};

}  // namespace facet::render
