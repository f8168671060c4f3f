// Fuzz target: Wavefront OBJ files (renderer/geometry/obj_loader.cpp, through tinyobjloader),
// loaded flat and smooth, then one level of Loop subdivision (renderer/geometry/subdivide.h)
// and the per-corner normals the renderer reads at hits.
#include "brdf/util/error.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"
#include "renderer/geometry/mesh.h"
#include "renderer/geometry/subdivide.h"

namespace facet::fuzz {

int fuzz_obj(const uint8_t* data, size_t size) {
  const std::string path = write_input("input.obj", data, size);
  for (bool smooth : {false, true}) {
    try {
      render::TriangleMesh m = render::load_obj(path, render::Transform::scale({2.f, 2.f, 2.f}), smooth);
      if (m.triangle_count() <= 2000) m = render::loop_subdivide(m, 1, smooth);
      m.build_corner_normals();
      for (size_t t = 0; t < m.triangle_count(); ++t) (void)m.triangle_area(t);
    } catch (const Error&) {
    }
  }
  return 0;
}

}  // namespace facet::fuzz
