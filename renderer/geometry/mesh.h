// Triangle meshes: every shape of a scene becomes one (OBJ files through tinyobjloader, and
// the built-in sphere, rectangle and disk, tessellated with exact normals and UVs), and the
// surface quantities the integrator needs at a hit — position, geometric and shading normals,
// and a tangent for anisotropic materials (from the UVs, or a given direction).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "brdf/vec.h"
#include "renderer/geometry/transform.h"

namespace facet::render {

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  ///< per vertex (unit), or empty for flat shading
  std::vector<Vec2> uvs;      ///< per vertex, or empty
  std::vector<uint32_t> indices;  ///< three per triangle, counter-clockwise seen from outside
  /// Optional copy of `normals` laid out per triangle corner (normals[indices[3t + k]] at
  /// 3t + k), so that a hit reads its three normals from one place instead of through the
  /// index buffer (two dependent cache misses per hit on a large mesh). Built by
  /// build_corner_normals() once the mesh is final (the scene loader does); empty: unused.
  std::vector<Vec3> corner_normals;

  size_t triangle_count() const { return indices.size() / 3; }
  float triangle_area(size_t tri) const;
  /// Negate the normals and reverse the winding (an emitter or surface seen from inside).
  void flip();
  void apply(const Transform& t);
  /// Area-weighted vertex normals (for meshes that come without any).
  void compute_smooth_normals();
  /// Fill corner_normals from normals and indices (cleared if the mesh has no normals).
  void build_corner_normals();
};

/// How the tangent (local x axis) of a shape's shading frame is chosen.
struct TangentSpec {
  /// Auto: UVs if present, else any; Uv: dp/du; Vector: `vector` projected onto the tangent
  /// plane; Around: circumferential about the axis `vector` through the origin of the
  /// directions, i.e. axis × n (smooth everywhere except where n is parallel to the axis).
  enum class Kind { Auto, Uv, Vector, Around } kind = Kind::Auto;
  Vec3 vector{1, 0, 0};
};

/// Surface at a point of a triangle (Embree barycentrics: p = (1−u−v)·p0 + u·p1 + v·p2).
struct SurfacePoint {
  Vec3 p;
  Vec3 ng;     ///< geometric normal, on the side of the shading normal
  Frame frame; ///< shading frame: n = shading normal, s = tangent
};
SurfacePoint surface_point(const TriangleMesh& mesh, uint32_t tri, float u, float v,
                           const TangentSpec& tangent);
/// The same at a ray hit, from the hit's position p = o + t·d and the ray query's geometric
/// normal ng (any length; Embree's Ng = (p1 − p0) × (p2 − p0), as surface_point's): the
/// triangle's vertex positions are not read (they are a cache miss per hit on a large mesh).
SurfacePoint surface_point_at_hit(const TriangleMesh& mesh, uint32_t tri, float u, float v,
                                  const TangentSpec& tangent, const Vec3& p, const Vec3& ng);

/// Load a Wavefront OBJ (all of its objects, triangulated) and transform it. Throws
/// facet::Error naming the file if it is missing or malformed or holds no triangles.
/// Meshes without normals get smooth area-weighted ones when `smooth` is set.
TriangleMesh load_obj(const std::string& path, const Transform& transform, bool smooth = true);

/// Built-in shapes, with exact vertex normals and UVs.
TriangleMesh make_sphere(const Vec3& center, float radius, int segments = 96);
/// Parallelogram center ± edge_u ± edge_v (half-edge vectors), normal along edge_u × edge_v.
TriangleMesh make_rectangle(const Vec3& center, const Vec3& half_u, const Vec3& half_v);
/// Disk of `radius` around `center` facing `normal`.
TriangleMesh make_disk(const Vec3& center, const Vec3& normal, float radius, int segments = 96);

}  // namespace facet::render
