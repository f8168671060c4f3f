// Loop subdivision (renderer/geometry/subdivide.h): triangle counts, a closed mesh stays
// closed (every edge shared by two triangles, Euler characteristic 2) with its winding, an
// icosahedron rounds towards a sphere, a planar mesh stays in its plane (the rules are affine
// combinations), UVs are carried; the scene key "subdivide" and its limits.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "brdf/util/error.h"
#include "render_test_util.h"
#include "renderer/geometry/subdivide.h"

using namespace facet;
using namespace facet::render;
using Catch::Contains;

namespace {

TriangleMesh icosahedron() {
  const float g = 0.5f * (1 + std::sqrt(5.f));
  TriangleMesh m;
  m.positions = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : m.positions) p = normalize(p);
  m.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
               3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  return m;
}

// Every undirected edge's number of adjacent triangles.
std::map<std::pair<uint32_t, uint32_t>, int> edge_faces(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> e;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      ++e[{std::min(a, b), std::max(a, b)}];
    }
  return e;
}

double radius_spread(const TriangleMesh& m) {
  double lo = 1e30, hi = 0;
  for (const auto& p : m.positions) {
    lo = std::min(lo, double(length(p)));
    hi = std::max(hi, double(length(p)));
  }
  return hi / lo - 1;
}

}  // namespace

TEST_CASE("Loop subdivision of a closed mesh: counts, closed, outward, rounder") {
  TriangleMesh ico = icosahedron();
  // The input is outward-wound (the test would mean nothing otherwise).
  for (size_t t = 0; t < ico.triangle_count(); ++t) {
    const Vec3 &a = ico.positions[ico.indices[3 * t]], &b = ico.positions[ico.indices[3 * t + 1]],
               &c = ico.positions[ico.indices[3 * t + 2]];
    REQUIRE(dot(cross(b - a, c - a), a + b + c) > 0);
  }
  TriangleMesh prev = ico;
  double prev_move = 0;
  for (int levels = 1; levels <= 4; ++levels) {
    TriangleMesh m = loop_subdivide(ico, levels);
    INFO(levels << " levels");
    CHECK(m.triangle_count() == 20u << (2 * levels));
    auto edges = edge_faces(m);
    bool closed = std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
    CHECK(closed);
    CHECK(long(m.positions.size()) - long(edges.size()) + long(m.triangle_count()) == 2);  // V − E + F
    int inward = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const Vec3 &a = m.positions[m.indices[3 * t]], &b = m.positions[m.indices[3 * t + 1]],
                 &c = m.positions[m.indices[3 * t + 2]];
      inward += dot(cross(b - a, c - a), a + b + c) <= 0;
    }
    CHECK(inward == 0);
    // Smooth normals are there and point outward too.
    REQUIRE(m.normals.size() == m.positions.size());
    for (size_t i = 0; i < m.positions.size(); ++i) CHECK(dot(m.normals[i], m.positions[i]) > 0);
    // Convergence to the limit surface: the vertices of the previous level keep their indices
    // and move less each level — by the subdominant eigenvalue of Loop's subdivision matrix,
    // 3/8 + cos(2π/n)/4 = 0.45 (n = 5) or 0.5 (n = 6) per level; 0.75 leaves room.
    double move = 0;
    for (size_t i = 0; i < prev.positions.size(); ++i) move = std::max(move, double(length(m.positions[i] - prev.positions[i])));
    if (levels > 1) CHECK(move < 0.75 * prev_move);
    prev_move = move;
    prev = m;
  }
  // A sanity bound, not a precision claim: the limit of the unit icosahedron is a smooth,
  // nearly round surface (a wrong weight β would dent or blow it up by far more than 5 %).
  CHECK(radius_spread(prev) < 0.05);
}

TEST_CASE("Loop subdivision of a planar mesh with a boundary stays planar, UVs are carried") {
  TriangleMesh quad = make_rectangle({0, 0, 0.5f}, {1, 0, 0}, {0, 1, 0});  // z = 0.5, with UVs
  REQUIRE(quad.uvs.size() == quad.positions.size());
  TriangleMesh m = loop_subdivide(quad, 3, false);
  CHECK(m.triangle_count() == quad.triangle_count() * 64);
  CHECK(m.normals.empty());
  REQUIRE(m.uvs.size() == m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3& p = m.positions[i];
    CHECK(p.z == Approx(0.5f).margin(1e-6));  // affine combinations of points of the plane
    CHECK(std::abs(p.x) <= 1.f + 1e-6f);      // and of the square: convex combinations
    CHECK(std::abs(p.y) <= 1.f + 1e-6f);
    CHECK(m.uvs[i].x >= -1e-6f);
    CHECK(m.uvs[i].x <= 1.f + 1e-6f);
  }
  auto edges = edge_faces(m);
  int boundary = 0;
  for (const auto& e : edges) boundary += e.second == 1;
  CHECK(boundary == 4 * 8);  // each of the 4 sides split into 2³ edges
}

TEST_CASE("scene key subdivide: an OBJ shape subdivided at load, and its limits") {
  std::string dir = test::scratch_dir("subdivide_scene");
  auto scene_with = [&](const std::string& value) {
    return test::write_scene(dir, "s.json", R"({
      "camera": {"position": [0, 0.5, 3], "look_at": [0, 0.4, 0]},
      "film": {"width": 8, "height": 8},
      "materials": {"m": {"type": "diffuse", "reflectance": 0.5}},
      "shapes": [{"type": "obj", "file": ")" + test::source_dir() + R"(/scenes/meshes/bunny.obj", "material": "m",
                  "subdivide": )" + value + R"(}],
      "environment": {"type": "constant", "radiance": 1}
    })");
  };
  Scene one = load_scene(scene_with("1"));
  CHECK(one.shapes[0].mesh.triangle_count() == 4u * 3674u);
  CHECK_THROWS_WITH(load_scene(scene_with("9")), Contains("s.json") && Contains("subdivide"));
  CHECK_THROWS_WITH(load_scene(scene_with("8")), Contains("subdivide") && Contains("50 million"));
  CHECK_THROWS_WITH(load_scene(scene_with("\"two\"")), Contains("subdivide"));
}
