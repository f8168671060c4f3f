// Rusinkiewicz half/difference angles (Rusinkiewicz 1998, "A New Change of Variables for
// Efficient BRDF Representation"); see angles.h.
#include "brdf/angles.h"

namespace facet {

Vec3 rotate_z(const Vec3& v, float a) {
  float c = std::cos(a), s = std::sin(a);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

Vec3 rotate_y(const Vec3& v, float a) {
  float c = std::cos(a), s = std::sin(a);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

HalfDiff dirs_to_half_diff(const Vec3& wi, const Vec3& wo) {
  Vec3 h = normalize(wi + wo);
  if (h.x == 0 && h.y == 0 && h.z == 0) h = {0, 0, 1};
  HalfDiff a;
  a.theta_h = theta_of(h);
  a.phi_h = std::atan2(h.y, h.x);
  Vec3 d = rotate_y(rotate_z(wi, -a.phi_h), -a.theta_h);
  d = normalize(d);
  a.theta_d = theta_of(d);
  a.phi_d = std::atan2(d.y, d.x);
  return a;
}

void half_diff_to_dirs(const HalfDiff& a, Vec3& wi, Vec3& wo) {
  Vec3 d = spherical_direction(a.theta_d, a.phi_d);
  Vec3 h = spherical_direction(a.theta_h, a.phi_h);
  wi = rotate_z(rotate_y(d, a.theta_h), a.phi_h);
  wo = normalize(reflect(wi, h));
}

}  // namespace facet
