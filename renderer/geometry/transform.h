// Affine transforms of shapes in a scene: a 3×4 matrix applied to points, vectors and normals
// (normals by the inverse transpose), composed from scale, axis-angle rotation and translation.
#pragma once

#include <array>

#include "brdf/vec.h"

namespace facet::render {

class Transform {
 public:
  Transform() = default;
  static Transform scale(const Vec3& s);
  static Transform rotate(const Vec3& axis, float degrees);
  static Transform translate(const Vec3& t);
  /// this ∘ b: apply b first, then this.
  Transform operator*(const Transform& b) const;

  Vec3 point(const Vec3& p) const;
  Vec3 vector(const Vec3& v) const;
  /// Normal transform (inverse transpose of the linear part); not normalised.
  Vec3 normal(const Vec3& n) const;
  /// True if the transform mirrors (negative determinant): triangle winding flips.
  bool flips_handedness() const;

 private:
  // Row-major 3×4: m[r][0..2] linear part, m[r][3] translation.
  std::array<std::array<double, 4>, 3> m_{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
};

}  // namespace facet::render
