// The image module (renderer/image/image_io_module.h): `facet` maps OpenImageIO only when a
// command reads or writes an image. The dynamic linker's own log (LD_DEBUG=libs, on stderr)
// names every library whose initialiser runs; commands that touch no image must show neither
// the module nor OpenImageIO there, and a render that writes an EXR must show both. A missing
// module is a clear error that names where it was looked for, and leaves no output behind.
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

// The sanitizer build links the module in (renderer/CMakeLists.txt says why): these cases are
// about the loaded module and run in the Release build, where it is loaded.
#ifndef FACET_IMAGE_IO_STATIC
namespace {

/// The libraries whose initialisers ran, from an LD_DEBUG=libs log ("calling init: PATH").
Strings initialised_libraries(const std::string& log) {
  Strings libs;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (auto p = line.find("calling init: "); p != std::string::npos) libs.push_back(line.substr(p + 14));
  return libs;
}

bool any_contains(const Strings& libs, const std::string& name) {
  for (const auto& l : libs)
    if (l.find(name) != std::string::npos) return true;
  return false;
}

const Strings kTrace{"LD_DEBUG=libs"};

/// A 4×4 scene of one diffuse sphere, 2 spp (two parts for a batch render), as dir/scene.json.
void write_tiny_scene(const std::string& dir) {
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 4, "height": 4},
  "integrator": {"spp": 2, "max_depth": 2},
  "materials": {"m": {"type": "diffuse", "reflectance": 0.5}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
}

}  // namespace

TEST_CASE("image module: --help and info load neither it nor OpenImageIO, a render writing an EXR loads both", "[app]") {
  std::string dir = test::scratch_dir("cli_image_module");
  auto m = test::run_facet({"measure", "--model", "ggx_conductor", "--param", "alpha=0.3", "--preset", "small",
                            "--isotropic", "-o", "m.bsdf"},
                           dir);
  REQUIRE(m.status == 0);
  auto f = test::run_facet({"fit", "m.bsdf", "-o", "m.fbrdf", "--preset", "tiny"}, dir);
  INFO(f.err);
  REQUIRE(f.status == 0);

  for (const Strings& args : {Strings{"--help"}, Strings{"info", "m.fbrdf"}, Strings{"info", "m.bsdf"}}) {
    auto r = test::run_facet(args, dir, kTrace);
    INFO("facet " << args[0] << (args.size() > 1 ? " " + args[1] : ""));
    REQUIRE(r.status == 0);
    const Strings libs = initialised_libraries(r.err);
    // The log is there at all (else the checks below would pass for want of it): libc's
    // initialiser runs in every process.
    REQUIRE(any_contains(libs, "libc.so"));
    CHECK_FALSE(any_contains(libs, "libfacet_image_io"));
    CHECK_FALSE(any_contains(libs, "libOpenImageIO"));
  }

  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 4, "height": 4, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 1, "max_depth": 2, "seed": 3},
  "materials": {"m": {"type": "diffuse", "reflectance": 0.5}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
  auto r = test::run_facet({"render", "scene.json", "-o", "img", "--threads", "1"}, dir, kTrace);
  REQUIRE(r.status == 0);
  const Strings libs = initialised_libraries(r.err);
  CHECK(any_contains(libs, "libfacet_image_io"));
  CHECK(any_contains(libs, "libOpenImageIO"));
}

TEST_CASE("image module: a missing module fails the render naming the path tried, and writes nothing", "[app]") {
  std::string dir = test::scratch_dir("cli_image_module_missing");
  write_tiny_scene(dir);
  const std::string missing = dir + "/no/libfacet_image_io.so";
  auto r = test::run_facet({"render", "scene.json", "-o", "img", "--threads", "1"}, dir,
                           {"FACET_IMAGE_IO_MODULE=" + missing});
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("cannot load facet's image module") && Contains(missing) &&
                        Contains("No such file or directory"));
  CHECK(test::folder_entries(dir) == Strings{"scene.json"});
}
TEST_CASE("image module: a batch render task without the module fails naming the path, and writes no part", "[app]") {
  std::string dir = test::scratch_dir("cli_image_module_batch");
  write_tiny_scene(dir);
  REQUIRE(test::run_facet({"batch", "render", "scene.json", "--parts", "2", "-o", "plan"}, dir).status == 0);
  const std::string missing = dir + "/no/libfacet_image_io.so";
  auto r = test::run_facet({"batch", "task", "plan", "0"}, dir, {"FACET_IMAGE_IO_MODULE=" + missing});
  CHECK(r.status == 1);
  std::ifstream failed(dir + "/plan/results/0.failed");
  REQUIRE(failed.good());
  std::stringstream why;
  why << failed.rdbuf();
  CHECK_THAT(why.str(), Contains("cannot load facet's image module") && Contains(missing));
  CHECK_FALSE(std::ifstream(dir + "/plan/parts/part-0.exr").good());
  CHECK_FALSE(std::ifstream(dir + "/plan/results/0.json").good());
}
#endif  // FACET_IMAGE_IO_STATIC
