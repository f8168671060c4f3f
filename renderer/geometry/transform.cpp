// Affine transforms (see transform.h).
#include "renderer/geometry/transform.h"

#include <cmath>

#include "brdf/util/error.h"

namespace facet::render {

Transform Transform::scale(const Vec3& s) {
  if (s.x == 0 || s.y == 0 || s.z == 0) fail("transform: scale factors must be non-zero");
  Transform t;
  t.m_[0][0] = s.x;
  t.m_[1][1] = s.y;
  t.m_[2][2] = s.z;
  return t;
}

Transform Transform::rotate(const Vec3& axis_in, float degrees) {
  Vec3 a = normalize(axis_in);
  if (length(a) == 0) fail("transform: rotation axis must be non-zero");
  double th = degrees * kPiD / 180.0, c = std::cos(th), s = std::sin(th), C = 1 - c;
  double x = a.x, y = a.y, z = a.z;
  Transform t;
  t.m_[0] = {c + x * x * C, x * y * C - z * s, x * z * C + y * s, 0};
  t.m_[1] = {y * x * C + z * s, c + y * y * C, y * z * C - x * s, 0};
  t.m_[2] = {z * x * C - y * s, z * y * C + x * s, c + z * z * C, 0};
  return t;
}

Transform Transform::translate(const Vec3& v) {
  Transform t;
  t.m_[0][3] = v.x;
  t.m_[1][3] = v.y;
  t.m_[2][3] = v.z;
  return t;
}

Transform Transform::operator*(const Transform& b) const {
  Transform r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      double v = j == 3 ? m_[i][3] : 0.0;
      for (int k = 0; k < 3; ++k) v += m_[i][k] * b.m_[k][j];
      r.m_[i][j] = v;
    }
  return r;
}

Vec3 Transform::point(const Vec3& p) const {
  Vec3 v = vector(p);
  return {float(v.x + m_[0][3]), float(v.y + m_[1][3]), float(v.z + m_[2][3])};
}

Vec3 Transform::vector(const Vec3& v) const {
  return {float(m_[0][0] * v.x + m_[0][1] * v.y + m_[0][2] * v.z),
          float(m_[1][0] * v.x + m_[1][1] * v.y + m_[1][2] * v.z),
          float(m_[2][0] * v.x + m_[2][1] * v.y + m_[2][2] * v.z)};
}

Vec3 Transform::normal(const Vec3& n) const {
  // Inverse transpose = cofactor matrix / det; the 1/det only scales, and its sign is kept.
  const auto& a = m_;
  double c[3][3] = {{a[1][1] * a[2][2] - a[1][2] * a[2][1], a[1][2] * a[2][0] - a[1][0] * a[2][2],
                     a[1][0] * a[2][1] - a[1][1] * a[2][0]},
                    {a[0][2] * a[2][1] - a[0][1] * a[2][2], a[0][0] * a[2][2] - a[0][2] * a[2][0],
                     a[0][1] * a[2][0] - a[0][0] * a[2][1]},
                    {a[0][1] * a[1][2] - a[0][2] * a[1][1], a[0][2] * a[1][0] - a[0][0] * a[1][2],
                     a[0][0] * a[1][1] - a[0][1] * a[1][0]}};
  double det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
  double s = det < 0 ? -1.0 : 1.0;
  return {float(s * (c[0][0] * n.x + c[0][1] * n.y + c[0][2] * n.z)),
          float(s * (c[1][0] * n.x + c[1][1] * n.y + c[1][2] * n.z)),
          float(s * (c[2][0] * n.x + c[2][1] * n.y + c[2][2] * n.z))};
}

bool Transform::flips_handedness() const {
  const auto& a = m_;
  double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  return det < 0;
}

}  // namespace facet::render
