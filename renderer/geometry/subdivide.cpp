// Loop subdivision (see subdivide.h).
#include "renderer/geometry/subdivide.h"

#include <cmath>
#include <unordered_map>

namespace facet::render {
namespace {

uint64_t edge_key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); }

struct Edge {
  uint32_t a, b;           ///< endpoints
  uint32_t opposite[2];    ///< the third vertex of each adjacent triangle
  int faces = 0;           ///< adjacent triangles (1: boundary; > 2: non-manifold)
  uint32_t new_vertex = 0;
};

TriangleMesh subdivide_once(const TriangleMesh& m) {
  const size_t nv = m.positions.size(), nt = m.triangle_count();
  const bool uvs = m.uvs.size() == nv;
  // Edges in the order the triangles first meet them (so the new vertices' numbering does
  // not depend on the hash map's), with their adjacent triangles' third vertices.
  std::unordered_map<uint64_t, uint32_t> edge_index;
  edge_index.reserve(3 * nt);
  std::vector<Edge> edges;
  edges.reserve(3 * nt / 2 + 3);
  std::vector<uint32_t> tri_edges(3 * nt);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3], c = m.indices[3 * t + (k + 2) % 3];
      auto [it, added] = edge_index.try_emplace(edge_key(a, b), uint32_t(edges.size()));
      if (added) edges.push_back(Edge{a, b, {0, 0}, 0, uint32_t(nv + edges.size())});
      Edge& e = edges[it->second];
      if (e.faces < 2) e.opposite[e.faces] = c;
      ++e.faces;
      tri_edges[3 * t + k] = e.new_vertex;  // edge k runs from corner k to corner k + 1
    }
  // Old vertices: valence (ring neighbours) and, on the boundary, the two boundary neighbours.
  std::vector<Vec3> ring_sum(nv, Vec3{});
  std::vector<int> valence(nv, 0), boundary_count(nv, 0);
  std::vector<Vec3> boundary_sum(nv, Vec3{});
  for (const Edge& e : edges) {
    ring_sum[e.a] += m.positions[e.b];
    ring_sum[e.b] += m.positions[e.a];
    ++valence[e.a];
    ++valence[e.b];
    if (e.faces != 2) {
      boundary_sum[e.a] += m.positions[e.b];
      boundary_sum[e.b] += m.positions[e.a];
      ++boundary_count[e.a];
      ++boundary_count[e.b];
    }
  }
  TriangleMesh out;
  out.positions.resize(nv);
  if (uvs) out.uvs = m.uvs;
  for (size_t i = 0; i < nv; ++i) {
    const Vec3& p = m.positions[i];
    if (boundary_count[i] == 2) {
      out.positions[i] = p * 0.75f + boundary_sum[i] * 0.125f;  // boundary curve: 1/8, 3/4, 1/8
    } else if (boundary_count[i] > 0 || valence[i] < 3) {
      out.positions[i] = p;  // a corner or non-manifold vertex stays put
    } else {
      double n = valence[i], c = 0.375 + 0.25 * std::cos(2 * kPiD / n);
      float beta = float((0.625 - c * c) / n);
      out.positions[i] = p * (1.f - float(n) * beta) + ring_sum[i] * beta;
    }
  }
  for (const Edge& e : edges) {
    const Vec3 &a = m.positions[e.a], &b = m.positions[e.b];
    if (e.faces == 2)
      out.positions.push_back((a + b) * 0.375f + (m.positions[e.opposite[0]] + m.positions[e.opposite[1]]) * 0.125f);
    else
      out.positions.push_back((a + b) * 0.5f);
    if (uvs) out.uvs.push_back((m.uvs[e.a] + m.uvs[e.b]) * 0.5f);
  }
  out.indices.reserve(12 * nt);
  for (size_t t = 0; t < nt; ++t) {
    uint32_t v0 = m.indices[3 * t], v1 = m.indices[3 * t + 1], v2 = m.indices[3 * t + 2];
    uint32_t e01 = tri_edges[3 * t], e12 = tri_edges[3 * t + 1], e20 = tri_edges[3 * t + 2];
    // The corner triangles and the middle one, all with the parent's winding.
    out.indices.insert(out.indices.end(), {v0, e01, e20, e01, v1, e12, e20, e12, v2, e01, e12, e20});
  }
  return out;
}

}  // namespace

TriangleMesh loop_subdivide(const TriangleMesh& mesh, int levels, bool smooth_normals) {
  TriangleMesh m = mesh;
  for (int i = 0; i < levels; ++i) m = subdivide_once(m);
  m.normals.clear();
  m.corner_normals.clear();
  if (smooth_normals) m.compute_smooth_normals();
  return m;
}

}  // namespace facet::render
