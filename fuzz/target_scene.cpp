// Fuzz target: scene files (renderer/scene/scene_loader.h): the JSON (with the dictionary
// fuzz/dict/scene.dict), every key's validation, materials (analytic, diffuse, spectra),
// shapes (a small valid OBJ, mesh.obj, sits beside the scene file), lights, the environment
// and the Embree BVH. The output is pointed into the scratch folder, so that nothing the
// input names is ever written; rendering is not part of it.
#include "brdf/util/error.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"
#include "renderer/scene/scene_loader.h"

namespace facet::fuzz {

namespace {
const char kMesh[] =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
    "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";
}

int fuzz_scene(const uint8_t* data, size_t size) {
  static const std::string mesh = write_input("mesh.obj", kMesh, sizeof kMesh - 1);
  (void)mesh;
  const std::string path = write_input("scene.json", data, size);
  try {
    (void)render::list_measured_materials(path);
  } catch (const Error&) {
  }
  try {
    render::SceneOptions o;
    o.output = scratch_dir() + "/out/render";
    o.threads = 1;
    o.compress.progress = false;
    render::Scene s = render::load_scene(path, o);
    (void)s.triangle_count();
    (void)s.measured_files();
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
