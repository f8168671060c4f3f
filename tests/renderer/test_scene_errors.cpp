// Scene-file errors name the file and the key and say what was expected: a missing mesh, an
// unknown material, a wrong type, an unknown key, invalid JSON; every error of the scene (an
// analytic model's parameters included) comes before any material loads, and materials that
// need a fit load last; only referenced materials are loaded; list_measured_materials reads
// the file alone; a legal film too large for the memory there is is refused up front.
#include <catch2/catch.hpp>

#include <cstdlib>

#include "brdf/util/error.h"
#include "brdf/util/memory.h"
#include "renderer/film/spectral_film.h"
#include "render_test_util.h"

using namespace facet;
using namespace facet::render;
using Catch::Contains;

namespace {
std::string scene_with(const std::string& dir, const std::string& materials, const std::string& shapes) {
  return test::write_scene(dir, "bad.json", R"({"materials": )" + materials + R"(, "shapes": )" + shapes + "}");
}
}  // namespace

TEST_CASE("scene errors name the file and the key") {
  std::string dir = test::scratch_dir("scene_errors");
  std::string file = dir + "/bad.json";
  SECTION("missing mesh") {
    auto p = scene_with(dir, R"({"m": {"type": "diffuse"}})", R"([{"type": "obj", "file": "nope.obj", "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("shapes[0].file") && Contains("nope.obj"));
  }
  SECTION("unknown material name") {
    auto p = scene_with(dir, R"({"m": {"type": "diffuse"}})", R"([{"type": "sphere", "radius": 1, "material": "gold"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("shapes[0].material") && Contains("unknown material 'gold'"));
  }
  SECTION("unknown material type") {
    auto p = scene_with(dir, R"({"m": {"type": "unobtainium"}})", R"([{"type": "sphere", "radius": 1, "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("materials.m") && Contains("unobtainium"));
  }
  SECTION("wrong type") {
    auto p = scene_with(dir, R"({"m": {"type": "diffuse"}})", R"([{"type": "sphere", "radius": "big", "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("shapes[0].radius") && Contains("expected a number"));
  }
  SECTION("a reflectance above 1") {
    auto p = scene_with(dir, R"({"m": {"type": "diffuse", "reflectance": 1.5}})", R"([{"type": "sphere", "radius": 1, "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("materials.m.reflectance"));
  }
  SECTION("unknown key (a typo)") {
    auto p = scene_with(dir, R"({"m": {"type": "diffuse"}})", R"([{"type": "sphere", "radus": 1, "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("shapes[0].radus") && Contains("unknown key"));
  }
  SECTION("a missing measured file") {
    auto p = scene_with(dir, R"({"w": {"type": "measured", "file": "wing.bsdf"}})", R"([{"type": "sphere", "radius": 1, "material": "w"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("materials.w.file") && Contains("wing.bsdf"));
  }
  SECTION("not JSON") {
    auto p = test::write_scene(dir, "bad.json", "{\"shapes\": [");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("not valid JSON"));
    // The JSON library's exception name is no help to a user (the catalogue's 'scene-syntax'
    // cases: it was in every such message).
    CHECK_THROWS_WITH(load_scene(p), !Contains("json.exception") && Contains("line 1, column 13") &&
                                         Contains("unexpected end of input"));
  }
  SECTION("missing scene file") {
    CHECK_THROWS_WITH(load_scene(dir + "/none.json"), Contains("none.json"));
  }
  SECTION("a shape without material or emission") {
    auto p = scene_with(dir, "{}", R"([{"type": "sphere", "radius": 1}])");
    CHECK_THROWS_WITH(load_scene(p), Contains("shapes[0].material"));
  }
}

TEST_CASE("only the materials the shapes reference are loaded") {
  std::string dir = test::scratch_dir("scene_refs");
  // 'unused' points at a file that does not exist: loading it would fail.
  auto p = scene_with(dir, R"({"m": {"type": "lambertian", "albedo": 0.3},
                               "unused": {"type": "measured", "file": "missing.bsdf"}})",
                      R"([{"type": "sphere", "radius": 1, "material": "m"}])");
  Scene s = load_scene(p);
  REQUIRE(s.materials.size() == 1);
  CHECK(s.materials[0].kind == MaterialKind::Analytic);  // through make_model
  CHECK(s.measured_files().empty());
  CHECK(list_measured_materials(p).empty());
  // Analytic-model parameter typos are reported by the model registry, located in the file.
  auto q = scene_with(dir, R"({"m": {"type": "lambertian", "albdo": 0.3}})", R"([{"type": "sphere", "radius": 1, "material": "m"}])");
  CHECK_THROWS_WITH(load_scene(q), Contains("materials.m") && Contains("albdo"));
}

TEST_CASE("the whole scene is checked before a material loads, and fits load last") {
  // Junk posing as measured files: loading either material fails naming its file, so which
  // file an error names tells which material was loaded first. 'c' (compressed: a fit, minutes
  // on a real file) comes first in the shapes; every other error must be found before it.
  std::string dir = test::scratch_dir("scene_order");
  std::string file = dir + "/bad.json";
  test::write_scene(dir, "fit.bsdf", "tensor");
  test::write_scene(dir, "plain.bsdf", "tensor");
  const std::string c = R"("c": {"type": "compressed", "file": "fit.bsdf"})";
  SECTION("a missing mesh") {
    auto p = scene_with(dir, "{" + c + "}",
                        R"([{"type": "sphere", "radius": 1, "material": "c"}, {"type": "obj", "file": "nope.obj", "material": "c"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains(file) && Contains("shapes[1].file") && Contains("nope.obj"));
  }
  SECTION("an analytic model's unknown parameter (only the registry knows the names)") {
    auto p = scene_with(dir, "{" + c + R"(, "g": {"type": "ggx_conductor", "alpah": 0.3}})",
                        R"([{"type": "sphere", "radius": 1, "material": "c"}, {"type": "disk", "radius": 1, "material": "g"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains("materials.g") && Contains("alpah") && !Contains("fit.bsdf"));
  }
  SECTION("an analytic model's parameter out of range") {
    auto p = scene_with(dir, "{" + c + R"(, "l": {"type": "lambertian", "albedo": 7}})",
                        R"([{"type": "sphere", "radius": 1, "material": "c"}, {"type": "disk", "radius": 1, "material": "l"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains("materials.l") && !Contains("fit.bsdf"));
  }
  SECTION("a bad measured file of a material that needs no fit") {
    auto p = scene_with(dir, "{" + c + R"(, "m": {"type": "measured", "file": "plain.bsdf"}})",
                        R"([{"type": "sphere", "radius": 1, "material": "c"}, {"type": "disk", "radius": 1, "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains("materials.m") && Contains("plain.bsdf") && !Contains("fit.bsdf"));
  }
  SECTION("the fit itself, once everything else is good") {
    auto p = scene_with(dir, "{" + c + R"(, "m": {"type": "lambertian"}})",
                        R"([{"type": "sphere", "radius": 1, "material": "c"}, {"type": "disk", "radius": 1, "material": "m"}])");
    CHECK_THROWS_WITH(load_scene(p), Contains("materials.c") && Contains("fit.bsdf"));
  }
}

TEST_CASE("list_measured_materials resolves paths against the scene file") {
  std::string dir = test::scratch_dir("scene_measured");
  auto p = scene_with(dir, R"({"w": {"type": "measured", "file": "data/wing.bsdf"},
                               "c": {"type": "compressed", "file": "data/wing.bsdf"}})",
                      R"([{"type": "sphere", "radius": 1, "material": "w"}, {"type": "disk", "radius": 1, "material": "c"}])");
  auto files = list_measured_materials(p);
  REQUIRE(files.size() == 1);
  CHECK(files[0] == dir + "/data/wing.bsdf");
}

TEST_CASE("the bundled scenes parse") {
  // Scenes whose materials are all available in every build (the Morpho scene needs a
  // measured file made by `facet measure`, see scenes/README.md).
  for (const char* name : {"default.json", "furnace.json", "dense.json", "area_light.json"}) {
    INFO(name);
    Scene s = load_scene(test::source_dir() + "/scenes/" + name, test::overrides(1, 0, 8));
    CHECK(s.shapes.size() >= 1);
    CHECK(s.triangle_count() > 0);
    // The dense scene's bunny: 3,674 triangles × 4⁴, plus the ground's 2.
    if (std::string(name) == "dense.json") CHECK(s.triangle_count() == 3674u * 256u + 2u);
    if (std::string(name) == "area_light.json") {  // lit by its disk light alone
      CHECK(s.area_lights.size() == 1);
      CHECK_FALSE(s.environment);
    }
  }
  auto files = list_measured_materials(test::source_dir() + "/scenes/morpho.json");
  CHECK(files.size() == 1);
}

namespace {
/// FACET_MEMORY_LIMIT set for the scope (memory_budget reads it), unset after.
struct MemoryLimit {
  explicit MemoryLimit(const char* v) { setenv("FACET_MEMORY_LIMIT", v, 1); }
  ~MemoryLimit() { unsetenv("FACET_MEMORY_LIMIT"); }
};
}  // namespace

TEST_CASE("a legal film too large for the memory there is is refused up front, with the memory needed and available") {
  std::string dir = test::scratch_dir("scene_film_memory");
  auto p = test::write_scene(dir, "big.json", R"({"film": {"width": 16384, "height": 16384},
    "materials": {"m": {"type": "diffuse"}}, "shapes": [{"type": "sphere", "radius": 1, "material": "m"}]})");
  {
    MemoryLimit limit("2G");
    std::string msg = "(no error)";
    try {
      load_scene(p);
    } catch (const Error& e) {
      msg = e.what();
    }
    INFO(msg);
    const std::string needed = format_bytes(film_render_bytes(16384, 16384));
    CHECK_THAT(msg, Contains(p) && Contains("16384×16384") && Contains("needs " + needed) &&
                        Contains("2.0 GB is available") && Contains("FACET_MEMORY_LIMIT=2G"));
    // --width/--height are said when they made the film.
    SceneOptions so;
    so.width = 16384;
    so.height = 16384;
    auto small = test::write_scene(dir, "small.json", R"({"film": {"width": 8, "height": 8},
      "materials": {"m": {"type": "diffuse"}}, "shapes": [{"type": "sphere", "radius": 1, "material": "m"}]})");
    CHECK_THROWS_WITH(load_scene(small, so), Contains("with --width/--height") && Contains("needs"));
    // A plan made here for renders elsewhere does not refuse it.
    SceneOptions plan;
    plan.check_memory = false;
    CHECK_NOTHROW(load_scene(p, plan));
  }
  // 16384² needs about 34 GB: what the render holds.
  CHECK(film_render_bytes(16384, 16384) > 30'000'000'000ull);
  CHECK_THROWS_WITH([] { MemoryLimit bad("lots"); (void)memory_budget(); }(),
                    Contains("FACET_MEMORY_LIMIT") && Contains("'lots'"));
}
