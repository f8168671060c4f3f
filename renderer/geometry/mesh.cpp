// Triangle meshes and their surface quantities (see mesh.h).
#include "renderer/geometry/mesh.h"

#include <cmath>

#include "brdf/util/error.h"

namespace facet::render {

float TriangleMesh::triangle_area(size_t tri) const {
  const Vec3& a = positions[indices[3 * tri]];
  const Vec3& b = positions[indices[3 * tri + 1]];
  const Vec3& c = positions[indices[3 * tri + 2]];
  return 0.5f * length(cross(b - a, c - a));
}

void TriangleMesh::flip() {
  corner_normals.clear();  // stale: build_corner_normals() again when final
  for (auto& n : normals) n = -n;
  for (size_t t = 0; t < triangle_count(); ++t) std::swap(indices[3 * t + 1], indices[3 * t + 2]);
}

void TriangleMesh::apply(const Transform& t) {
  corner_normals.clear();
  for (auto& p : positions) p = t.point(p);
  for (auto& n : normals) n = normalize(t.normal(n));
  if (t.flips_handedness())
    for (size_t i = 0; i < triangle_count(); ++i) std::swap(indices[3 * i + 1], indices[3 * i + 2]);
}

void TriangleMesh::compute_smooth_normals() {
  corner_normals.clear();
  normals.assign(positions.size(), Vec3{});
  for (size_t t = 0; t < triangle_count(); ++t) {
    uint32_t i0 = indices[3 * t], i1 = indices[3 * t + 1], i2 = indices[3 * t + 2];
    Vec3 n = cross(positions[i1] - positions[i0], positions[i2] - positions[i0]);  // |n| = 2·area
    normals[i0] += n;
    normals[i1] += n;
    normals[i2] += n;
  }
  for (auto& n : normals) n = normalize(n);
}

namespace {

// The shading frame of a surface point whose p and geometric normal are set: the interpolated
// vertex normal (ng turned to its side) and the tangent the spec asks for.
void shade(const TriangleMesh& m, uint32_t tri, float u, float v, const TangentSpec& tangent, SurfacePoint& sp) {
  float w = 1.f - u - v;
  Vec3 ns = sp.ng;
  if (!m.normals.empty()) {
    Vec3 n;
    if (m.corner_normals.size() == m.indices.size()) {
      const Vec3* c = &m.corner_normals[3 * size_t(tri)];
      n = c[0] * w + c[1] * u + c[2] * v;
    } else {
      n = m.normals[m.indices[3 * tri]] * w + m.normals[m.indices[3 * tri + 1]] * u + m.normals[m.indices[3 * tri + 2]] * v;
    }
    float len2 = dot(n, n);
    if (len2 > 0 && std::isfinite(len2)) ns = n * (1.f / std::sqrt(len2));
    if (dot(ns, sp.ng) < 0) sp.ng = -sp.ng;
  }
  Vec3 hint{};
  bool have_hint = false;
  bool want_uv = tangent.kind == TangentSpec::Kind::Uv ||
                 (tangent.kind == TangentSpec::Kind::Auto && !m.uvs.empty());
  if (tangent.kind == TangentSpec::Kind::Vector) {
    hint = tangent.vector;
    have_hint = true;
  } else if (tangent.kind == TangentSpec::Kind::Around) {
    hint = cross(tangent.vector, ns);
    have_hint = true;
  } else if (want_uv && !m.uvs.empty()) {
    // dp/du from the UV parameterisation of the triangle.
    uint32_t i0 = m.indices[3 * tri], i1 = m.indices[3 * tri + 1], i2 = m.indices[3 * tri + 2];
    Vec3 e1 = m.positions[i1] - m.positions[i0], e2 = m.positions[i2] - m.positions[i0];
    Vec2 d1 = m.uvs[i1] - m.uvs[i0], d2 = m.uvs[i2] - m.uvs[i0];
    float det = d1.x * d2.y - d1.y * d2.x;
    if (std::abs(det) > 1e-12f) {
      hint = (e1 * d2.y - e2 * d1.y) / det;
      have_hint = true;
    }
  }
  sp.frame = have_hint ? Frame::from_normal_tangent(ns, hint) : Frame::from_normal(ns);
}

}  // namespace

void TriangleMesh::build_corner_normals() {
  corner_normals.clear();
  if (normals.empty()) return;
  corner_normals.resize(indices.size());
  for (size_t k = 0; k < indices.size(); ++k) corner_normals[k] = normals[indices[k]];
}

SurfacePoint surface_point(const TriangleMesh& m, uint32_t tri, float u, float v,
                           const TangentSpec& tangent) {
  uint32_t i0 = m.indices[3 * tri], i1 = m.indices[3 * tri + 1], i2 = m.indices[3 * tri + 2];
  const Vec3 &p0 = m.positions[i0], &p1 = m.positions[i1], &p2 = m.positions[i2];
  float w = 1.f - u - v;
  SurfacePoint sp;
  sp.p = p0 * w + p1 * u + p2 * v;
  sp.ng = normalize(cross(p1 - p0, p2 - p0));
  shade(m, tri, u, v, tangent, sp);
  return sp;
}

SurfacePoint surface_point_at_hit(const TriangleMesh& m, uint32_t tri, float u, float v, const TangentSpec& tangent,
                                  const Vec3& p, const Vec3& ng) {
  SurfacePoint sp;
  sp.p = p;
  float len2 = dot(ng, ng);
  // A degenerate triangle cannot be hit by Embree; should its normal still be zero, the
  // vertices give it.
  if (!(len2 > 0) || !std::isfinite(len2)) return surface_point(m, tri, u, v, tangent);
  sp.ng = ng * (1.f / std::sqrt(len2));
  shade(m, tri, u, v, tangent, sp);
  return sp;
}

TriangleMesh make_sphere(const Vec3& center, float radius, int segments) {
  if (!(radius > 0)) fail("sphere: radius must be > 0, got ", radius);
  TriangleMesh m;
  int nphi = segments, ntheta = segments / 2;
  for (int j = 0; j <= ntheta; ++j) {
    float theta = kPi * j / ntheta;
    for (int i = 0; i <= nphi; ++i) {
      float phi = 2 * kPi * i / nphi;
      // z-up parameterisation around the world y axis: y = cos θ.
      Vec3 n{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
      m.positions.push_back(center + n * radius);
      m.normals.push_back(n);
      m.uvs.push_back({float(i) / nphi, float(j) / ntheta});
    }
  }
  auto idx = [&](int i, int j) { return uint32_t(j * (nphi + 1) + i); };
  for (int j = 0; j < ntheta; ++j)
    for (int i = 0; i < nphi; ++i) {
      uint32_t a = idx(i, j), b = idx(i + 1, j), c = idx(i, j + 1), d = idx(i + 1, j + 1);
      // Outward winding: (a, c, b) and (b, c, d) for y = cos θ, φ increasing to −z.
      if (j != 0) m.indices.insert(m.indices.end(), {a, c, b});
      if (j != ntheta - 1) m.indices.insert(m.indices.end(), {b, c, d});
    }
  return m;
}

TriangleMesh make_rectangle(const Vec3& center, const Vec3& hu, const Vec3& hv) {
  Vec3 n = normalize(cross(hu, hv));
  if (length(n) == 0) fail("rectangle: edge vectors must be non-zero and not parallel");
  TriangleMesh m;
  m.positions = {center - hu - hv, center + hu - hv, center + hu + hv, center - hu + hv};
  m.normals.assign(4, n);
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

TriangleMesh make_disk(const Vec3& center, const Vec3& normal, float radius, int segments) {
  if (!(radius > 0)) fail("disk: radius must be > 0, got ", radius);
  Vec3 n = normalize(normal);
  if (length(n) == 0) fail("disk: normal must be non-zero");
  Frame f = Frame::from_normal(n);
  TriangleMesh m;
  m.positions.push_back(center);
  m.normals.push_back(n);
  m.uvs.push_back({0.5f, 0.5f});
  for (int i = 0; i < segments; ++i) {
    float phi = 2 * kPi * i / segments;
    Vec3 d = f.s * std::cos(phi) + f.t * std::sin(phi);
    m.positions.push_back(center + d * radius);
    m.normals.push_back(n);
    m.uvs.push_back({0.5f + 0.5f * std::cos(phi), 0.5f + 0.5f * std::sin(phi)});
  }
  for (int i = 0; i < segments; ++i)
    m.indices.insert(m.indices.end(), {0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % segments)});
  return m;
}

}  // namespace facet::render
