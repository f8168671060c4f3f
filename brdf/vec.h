// Small fixed-size vectors (float) for directions and 2-D sample points, and an orthonormal
// shading frame. Local frame convention everywhere in facet: z = surface normal, x = tangent
// (the direction anisotropic materials align their first roughness axis with).
#pragma once

#include <algorithm>
#include <cmath>

namespace facet {

struct Vec2 {
  float x = 0, y = 0;
  constexpr Vec2() = default;
  constexpr Vec2(float x_, float y_) : x(x_), y(y_) {}
  constexpr float operator[](int i) const { return i == 0 ? x : y; }
  constexpr Vec2 operator+(Vec2 b) const { return {x + b.x, y + b.y}; }
  constexpr Vec2 operator-(Vec2 b) const { return {x - b.x, y - b.y}; }
  constexpr Vec2 operator*(float s) const { return {x * s, y * s}; }
};

struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3 operator+(const Vec3& b) const { return {x + b.x, y + b.y, z + b.z}; }
  constexpr Vec3 operator-(const Vec3& b) const { return {x - b.x, y - b.y, z - b.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3 operator*(const Vec3& b) const { return {x * b.x, y * b.y, z * b.z}; }
  constexpr Vec3& operator+=(const Vec3& b) { x += b.x; y += b.y; z += b.z; return *this; }
  constexpr Vec3& operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
};

constexpr Vec3 operator*(float s, const Vec3& v) { return v * s; }
constexpr float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3& v) { return std::sqrt(dot(v, v)); }
/// Unit vector along v; the zero vector stays zero (no NaN).
inline Vec3 normalize(const Vec3& v) {
  float l = length(v);
  return l > 0 ? v / l : Vec3{};
}
/// Mirror direction of w about the unit vector n (both pointing away from the surface).
constexpr Vec3 reflect(const Vec3& w, const Vec3& n) { return 2.f * dot(w, n) * n - w; }

/// Orthonormal frame: local (x, y, z) = (tangent, bitangent, normal).
struct Frame {
  Vec3 s{1, 0, 0}, t{0, 1, 0}, n{0, 0, 1};

  /// Frame from a normal alone (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
  static Frame from_normal(const Vec3& n) {
    float sign = std::copysign(1.f, n.z);
    float a = -1.f / (sign + n.z);
    float b = n.x * n.y * a;
    Frame f;
    f.n = n;
    f.s = {1.f + sign * n.x * n.x * a, sign * b, -sign * n.x};
    f.t = {b, sign + n.y * n.y * a, -n.y};
    return f;
  }
  /// Frame from a normal and a tangent hint; the tangent is Gram-Schmidt orthogonalised and
  /// the frame falls back to from_normal when the hint is (nearly) parallel to n.
  static Frame from_normal_tangent(const Vec3& n, const Vec3& tangent) {
    Vec3 s = tangent - n * dot(n, tangent);
    float l = length(s);
    if (!(l > 1e-6f)) return from_normal(n);
    Frame f;
    f.n = n;
    f.s = s / l;
    f.t = cross(n, f.s);
    return f;
  }
  Vec3 to_local(const Vec3& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3 to_world(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr double kPiD = 3.14159265358979323846;

/// Trigonometry of a local-frame unit direction, safe at the poles and for slightly
/// non-unit inputs.
inline float cos_theta(const Vec3& w) { return w.z; }
inline float abs_cos_theta(const Vec3& w) { return std::abs(w.z); }
inline float sin_theta(const Vec3& w) { return std::sqrt(std::max(0.f, 1.f - w.z * w.z)); }
/// Elevation angle, robust near the pole: 2·asin(|w − z|/2).
inline float theta_of(const Vec3& w) {
  float dx = w.x, dy = w.y, dz = w.z - 1.f;
  return 2.f * std::asin(std::min(1.f, 0.5f * std::sqrt(dx * dx + dy * dy + dz * dz)));
}
inline float phi_of(const Vec3& w) { return std::atan2(w.y, w.x); }
inline Vec3 spherical_direction(float theta, float phi) {
  float st = std::sin(theta);
  return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

}  // namespace facet
