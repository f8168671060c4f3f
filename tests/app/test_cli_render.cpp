// `facet render` through the executable: a tiny scene (8×8 pixels, 2 spp; a measured material
// made by `facet measure` beside a diffuse one) writes its EXR and PNG with the overrides the
// command line gave; scene-file errors fail naming the file and the key, and write nothing; a
// film too large for the memory there is is refused up front.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "facet_cli.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

namespace {

/// A scene with the given materials and shapes, 8×8 pixels and 2 spp unless overridden.
void write_scene(const std::string& path, const std::string& materials, const std::string& shapes) {
  std::ofstream(path) << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 8, "height": 8, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 2, "max_depth": 3, "seed": 3},
  "materials": )" + materials + R"(,
  "shapes": )" + shapes + R"(,
  "environment": {"type": "studio"}
})";
}

}  // namespace

TEST_CASE("facet render: a tiny scene with a measured material writes EXR and PNG", "[app]") {
  std::string dir = test::scratch_dir("cli_render");
  auto m = test::run_facet({"measure", "--model", "ggx_conductor", "--param", "alpha=0.3", "--param", "metal=gold",
                            "--preset", "small", "--isotropic", "-o", "gold.bsdf"},
                           dir);
  INFO(m.err);
  REQUIRE(m.status == 0);
  CHECK_THAT(m.out, Contains("wrote gold.bsdf"));
  write_scene(dir + "/scene.json",
              R"({"gold": {"type": "measured", "file": "gold.bsdf"}, "grey": {"type": "diffuse", "reflectance": 0.4}})",
              R"([{"type": "sphere", "center": [-0.5, 0, 0], "radius": 0.45, "material": "gold"},
                  {"type": "sphere", "center": [0.5, 0, 0], "radius": 0.45, "material": "grey"}])");

  auto r = test::run_facet({"render", "scene.json", "-o", "img", "--spp", "1", "--seed", "7", "--threads", "2"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("wrote img.exr and img.png"));
  CHECK_THAT(r.err, Contains("material gold") && Contains("material grey"));
  CHECK(test::folder_entries(dir) == Strings{"gold.bsdf", "img.exr", "img.png", "scene.json"});

  render::ImageMetadata meta;
  render::Image img = render::read_image(dir + "/img.exr", &meta);
  CHECK(img.width == 8);
  CHECK(img.height == 8);
  CHECK(meta["facet:spp"] == "1");   // --spp overrides the scene's 2
  CHECK(meta["facet:seed"] == "7");  // --seed overrides the scene's 3
  CHECK(meta["facet:lambda_range_nm"] == "400-700");
  CHECK_THAT(meta["facet:materials"], Contains("gold=") && Contains("grey="));
  double sum = 0;
  bool finite = true, nonnegative = true;
  for (float v : img.pixels) {
    finite = finite && std::isfinite(v);
    nonnegative = nonnegative && v >= 0.f;
    sum += v;
  }
  CHECK(finite);
  CHECK(nonnegative);
  CHECK(sum > 0.0);  // the studio environment lights the spheres and is seen behind them
  render::Image png = render::read_image(dir + "/img.png");
  CHECK(png.width == 8);
  CHECK(png.height == 8);
}

TEST_CASE("facet render: without -o the outputs are named after the scene file", "[app]") {
  std::string dir = test::scratch_dir("cli_render_default_name");
  write_scene(dir + "/tiny.json", R"({"m": {"type": "lambertian", "albedo": 0.5}})",
              R"([{"type": "sphere", "radius": 0.8, "material": "m"}])");
  auto r = test::run_facet({"render", "tiny.json"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(test::folder_entries(dir) == Strings{"tiny.exr", "tiny.json", "tiny.png"});
  render::ImageMetadata meta;
  render::read_image(dir + "/tiny.exr", &meta);
  CHECK(meta["facet:spp"] == "2");  // the scene's own
}

TEST_CASE("facet render: scene errors name the file and the key and write nothing", "[app]") {
  std::string dir = test::scratch_dir("cli_render_bad");
  const std::string ok_materials = R"({"m": {"type": "diffuse"}})";
  const std::string sphere = R"([{"type": "sphere", "radius": 1, "material": "m"}])";
  std::string materials = ok_materials, shapes = sphere;
  Strings expect;
  SECTION("an unknown key (a typo)") {
    shapes = R"([{"type": "sphere", "radus": 1, "material": "m"}])";
    expect = {"shapes[0].radus", "unknown key"};
  }
  SECTION("a missing mesh") {
    shapes = R"([{"type": "obj", "file": "meshes/nope.obj", "material": "m"}])";
    expect = {"shapes[0].file", "nope.obj"};
  }
  SECTION("a shape naming an unknown material") {
    shapes = R"([{"type": "sphere", "radius": 1, "material": "gold"}])";
    expect = {"shapes[0].material", "unknown material 'gold'"};
  }
  SECTION("an unknown material type") {
    materials = R"({"m": {"type": "unobtainium"}})";
    expect = {"materials.m", "unobtainium"};
  }
  SECTION("a missing measured file") {
    materials = R"({"m": {"type": "measured", "file": "wing.bsdf"}})";
    expect = {"materials.m.file", "wing.bsdf"};
  }
  write_scene(dir + "/scene.json", materials, shapes);
  auto r = test::run_facet({"render", "scene.json", "-o", "img"}, dir);
  INFO(r.err);
  CHECK(r.status == 1);  // a facet::Error: one line on stderr, exit status 1
  CHECK_THAT(r.err, Contains("scene.json"));
  for (const auto& e : expect) CHECK_THAT(r.err, Contains(e));
  CHECK(test::folder_entries(dir) == Strings{"scene.json"});
}

TEST_CASE("facet render: a scene file that does not exist or is not JSON", "[app]") {
  std::string dir = test::scratch_dir("cli_render_no_scene");
  auto missing = test::run_facet({"render", "none.json"}, dir);
  CHECK(missing.status != 0);
  CHECK_THAT(missing.err, Contains("none.json"));
  test::write_bytes(dir + "/broken.json", "{\"shapes\": [");
  auto broken = test::run_facet({"render", "broken.json"}, dir);
  CHECK(broken.status == 1);
  CHECK_THAT(broken.err, Contains("broken.json") && Contains("not valid JSON"));
  CHECK(test::folder_entries(dir) == Strings{"broken.json"});
}

TEST_CASE("facet render: a legal 16384 x 16384 film too large for the memory there is is refused up front", "[app]") {
  std::string dir = test::scratch_dir("cli_render_memory");
  write_scene(dir + "/big.json", R"({"m": {"type": "diffuse"}})", R"([{"type": "sphere", "radius": 1, "material": "m"}])");
  // The memory budget as FACET_MEMORY_LIMIT gives it.
  auto r = test::run_facet({"render", "big.json", "--width", "16384", "--height", "16384", "-o", "out"}, dir,
                           {"FACET_MEMORY_LIMIT=4G"});
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("big.json") && Contains("16384×16384") && Contains("needs") &&
                        Contains("4.0 GB is available (FACET_MEMORY_LIMIT=4G)"));
  CHECK_THAT(r.err, !Contains("bad_alloc"));
  CHECK(test::folder_entries(dir) == Strings{"big.json"});
#if !defined(__SANITIZE_ADDRESS__)  // ASan's shadow memory does not start under ulimit -v
  // The memory budget as an address-space limit gives it (a batch job's ulimit -v): before,
  // the render's first allocation ended in "std::bad_alloc".
  const std::string cmd = "cd '" + dir + "' && ulimit -v 3000000 && '" + test::facet_executable() +
                          "' -q render big.json --width 16384 --height 16384 -o out 2> err.txt";
  const int status = std::system(cmd.c_str());
  std::ifstream in(dir + "/err.txt");
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  INFO(err);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  CHECK_THAT(err, Contains("needs") && Contains("ulimit -v") && !Contains("bad_alloc"));
#endif
}
