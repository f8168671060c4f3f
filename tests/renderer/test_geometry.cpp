// Geometry: transforms (normals by the inverse transpose, mirroring flips the winding),
// built-in shapes (outward normals, exact areas), OBJ loading (the bundled bunny, errors),
// shading frames with tangents from UVs, a vector, or circumferential about an axis, and
// Embree queries (hits, misses, occlusion).
#include <catch2/catch.hpp>

#include <fstream>

#include "brdf/util/error.h"
#include "renderer/embree_device.h"
#include "renderer/geometry/mesh.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::render;
using Catch::Contains;

TEST_CASE("transforms: points, vectors and normals") {
  Transform t = Transform::translate({1, 2, 3}) * Transform::rotate({0, 0, 1}, 90) * Transform::scale({2, 1, 1});
  Vec3 p = t.point({1, 0, 0});  // scale → (2,0,0), rotate → (0,2,0), translate → (1,4,3)
  CHECK(p.x == Approx(1).margin(1e-6));
  CHECK(p.y == Approx(4));
  CHECK(p.z == Approx(3));
  // A normal stays perpendicular to a transformed surface under non-uniform scale.
  Transform s = Transform::scale({3, 1, 1});
  Vec3 tangent = s.vector(normalize(Vec3{1, -1, 0})), n = s.normal(normalize(Vec3{1, 1, 0}));
  CHECK(dot(tangent, n) == Approx(0).margin(1e-6));
  CHECK(Transform::scale({-1, 1, 1}).flips_handedness());
  CHECK_FALSE(t.flips_handedness());
}

TEST_CASE("built-in shapes: outward normals and areas") {
  TriangleMesh sphere = make_sphere({0, 0, 0}, 2.f, 128);
  double area = 0;
  for (size_t t = 0; t < sphere.triangle_count(); ++t) {
    area += sphere.triangle_area(t);
    SurfacePoint sp = surface_point(sphere, uint32_t(t), 0.3f, 0.3f, {});
    CHECK(dot(sp.ng, sp.p) > 0);         // geometric normal outward
    CHECK(dot(sp.frame.n, sp.ng) > 0.9f);
  }
  // Inscribed polyhedron: area below 4πr² by O(1/segments²) (≈ 0.1% at 128 segments).
  CHECK(area == Approx(4 * kPi * 4).epsilon(2e-3));
  CHECK(area < 4 * kPi * 4);
  TriangleMesh rect = make_rectangle({0, 0, 0}, {2, 0, 0}, {0, 0, -1});
  CHECK(rect.triangle_area(0) + rect.triangle_area(1) == Approx(8));
  CHECK(surface_point(rect, 0, 0.2f, 0.2f, {}).ng.y == Approx(1));  // u × v = +y
  TriangleMesh disk = make_disk({0, 1, 0}, {0, -1, 0}, 1.f, 256);
  double da = 0;
  for (size_t t = 0; t < disk.triangle_count(); ++t) da += disk.triangle_area(t);
  CHECK(da == Approx(kPi).epsilon(1e-3));
  CHECK(surface_point(disk, 3, 0.2f, 0.2f, {}).ng.y == Approx(-1));
  CHECK_THROWS_AS(make_sphere({}, -1.f), Error);
  TriangleMesh flipped = sphere;
  flipped.flip();
  CHECK(dot(surface_point(flipped, 10, 0.3f, 0.3f, {}).ng, flipped.positions[flipped.indices[30]]) < 0);
}

TEST_CASE("shading frames: tangents from UVs, a vector, or around an axis") {
  TriangleMesh sphere = make_sphere({0, 0, 0}, 1.f, 64);
  for (uint32_t t : {100u, 1000u, 3000u}) {
    SurfacePoint uv = surface_point(sphere, t, 0.25f, 0.25f, {TangentSpec::Kind::Uv, {}});
    // dp/du runs along increasing φ: circumferential about y.
    CHECK(std::abs(uv.frame.s.y) < 0.05f);
    CHECK(dot(uv.frame.s, uv.frame.n) == Approx(0).margin(1e-5));
    SurfacePoint vec = surface_point(sphere, t, 0.25f, 0.25f, {TangentSpec::Kind::Vector, {0, 1, 0}});
    CHECK(dot(vec.frame.s, vec.frame.n) == Approx(0).margin(1e-5));
    CHECK(vec.frame.s.y > 0);  // the projection of +y keeps its sense
    SurfacePoint around = surface_point(sphere, t, 0.25f, 0.25f, {TangentSpec::Kind::Around, {0, 1, 0}});
    CHECK(std::abs(around.frame.s.y) < 1e-4f);
    CHECK(length(cross(around.frame.s, uv.frame.s)) < 0.1f);  // the same line as dp/du
    // Right-handed orthonormal frame.
    CHECK(dot(cross(around.frame.s, around.frame.t), around.frame.n) == Approx(1).margin(1e-5));
  }
}

TEST_CASE("OBJ: the bundled bunny loads, bad files are errors naming the file") {
  TriangleMesh bunny = load_obj(test::source_dir() + "/scenes/meshes/bunny.obj", Transform::scale({2, 2, 2}));
  CHECK(bunny.triangle_count() == 3674);
  CHECK(bunny.normals.size() == bunny.positions.size());  // smooth normals computed
  float ymin = 1e9f, ymax = -1e9f;
  for (const auto& p : bunny.positions) {
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  CHECK(ymin == Approx(0).margin(1e-5));
  CHECK(ymax == Approx(2).epsilon(1e-5));
  std::string dir = test::scratch_dir("obj");
  CHECK_THROWS_WITH(load_obj(dir + "/missing.obj", {}), Contains("missing.obj"));
  std::ofstream(dir + "/empty.obj") << "# nothing\nv 0 0 0\n";
  CHECK_THROWS_WITH(load_obj(dir + "/empty.obj", {}), Contains("empty.obj") && Contains("no triangles"));
  std::ofstream(dir + "/bad.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  CHECK_THROWS_WITH(load_obj(dir + "/bad.obj", {}), Contains("bad.obj"));
}

TEST_CASE("Embree scene: hits, misses, occlusion") {
  EmbreeScene scene;
  CHECK(scene.add_mesh(make_rectangle({0, 0, 0}, {1, 0, 0}, {0, 0, -1})) == 0u);
  CHECK(scene.add_mesh(make_sphere({0, 3, 0}, 0.5f)) == 1u);
  scene.commit();
  RayHit h = scene.intersect({0.2f, 1, 0.3f}, {0, -1, 0});
  REQUIRE(h.hit);
  CHECK(h.geom_id == 0u);
  CHECK(h.t == Approx(1));
  CHECK_FALSE(scene.intersect({0, 1, 0}, {0, -1, 0}, 0.f, 0.5f).hit);  // tfar before the plane
  CHECK_FALSE(scene.intersect({5, 1, 0}, {0, -1, 0}).hit);
  RayHit s = scene.intersect({0, 1, 0}, {0, 1, 0});
  REQUIRE(s.hit);
  CHECK(s.geom_id == 1u);
  CHECK(s.t == Approx(1.5f).epsilon(1e-3));
  CHECK(scene.occluded({0, 1, 0}, {0, 1, 0}, 0.f, 10.f));
  CHECK_FALSE(scene.occluded({0, 1, 0}, {0, 1, 0}, 0.f, 1.4f));
  CHECK_THROWS_AS(scene.add_mesh(make_sphere({}, 1.f)), Error);  // after commit
}

TEST_CASE("surface points at Embree hits agree with the ones from the vertices") {
  // The path tracer builds hit points from the ray (p = o + t·d) and Embree's Ng instead of
  // the triangle's vertices: the same point to float rounding of the two constructions
  // (|p| ≤ 2, t ≤ 4: a few 1e-7), the same geometric normal direction and side, the same
  // shading frame — for the bundled bunny (smooth normals, no UVs) and a UV sphere (tangent
  // from the UVs); and the same frame again from the per-corner normals.
  TriangleMesh bunny = load_obj(test::source_dir() + "/scenes/meshes/bunny.obj", {});
  TriangleMesh sphere = make_sphere({0, 0, 0}, 1.f, 64);
  TriangleMesh with_corners[2] = {bunny, sphere};
  for (auto& m : with_corners) {
    m.build_corner_normals();
    REQUIRE(m.corner_normals.size() == m.indices.size());
  }
  for (const TriangleMesh* m : {&bunny, &sphere}) {
    EmbreeScene scene;
    scene.add_mesh(*m);
    scene.commit();
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
      float a = 0.37f * i, b = 0.11f * i;
      Vec3 o{2.f * std::cos(a), 0.5f + 1.5f * std::sin(b), 2.f * std::sin(a)};
      Vec3 target{0.3f * std::sin(1.3f * i), 0.5f + 0.3f * std::cos(0.7f * i), 0.2f * std::sin(0.9f * i)};
      Vec3 d = normalize(target - o);
      RayHit h = scene.intersect(o, d);
      if (!h.hit) continue;
      ++hits;
      SurfacePoint v = surface_point(*m, h.prim_id, h.u, h.v, {});
      SurfacePoint r = surface_point_at_hit(*m, h.prim_id, h.u, h.v, {}, o + d * h.t, h.ng);
      CHECK(length(r.p - v.p) < 2e-6f);
      CHECK(dot(r.ng, v.ng) > 0.99999f);
      CHECK(dot(r.frame.n, v.frame.n) > 0.99999f);
      CHECK(dot(r.frame.s, v.frame.s) > 0.9999f);
      // The per-corner copy of the normals gives the very same frame.
      SurfacePoint c = surface_point_at_hit(with_corners[m == &bunny ? 0 : 1], h.prim_id, h.u, h.v, {}, o + d * h.t, h.ng);
      CHECK(c.frame.n.x == r.frame.n.x);
      CHECK(c.frame.n.y == r.frame.n.y);
      CHECK(c.frame.n.z == r.frame.n.z);
      CHECK(c.frame.s.x == r.frame.s.x);
    }
    CHECK(hits > 500);
  }
}
