// `facet fit` on every input format a user has (issue 9), through the executable: a MERL
// .binary and an RGB .bsdf written by `facet measure`, with both shipped presets, give an
// .fbrdf that `facet info` describes as RGB and that renders; checks that cannot pass are made
// before the fit, and a failure leaves an existing .fbrdf as it was.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "app/facet_cli.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;

TEST_CASE("facet fit: MERL and RGB .bsdf inputs, every preset, files that render", "[app]") {
  std::string dir = test::scratch_dir("cli_fit_inputs");
  auto m1 = test::run_facet({"measure", "--model", "plastic", "--param", "alpha=0.05", "--merl-max-theta", "85",
                             "-o", "plastic.binary"}, dir);
  auto m2 = test::run_facet({"measure", "--model", "ggx_conductor", "--param", "alpha=0.2", "--preset", "small",
                             "--rgb", "--isotropic", "-o", "gold_rgb.bsdf"}, dir);
  INFO(m1.err << m2.err);
  REQUIRE(m1.status == 0);
  REQUIRE(m2.status == 0);
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 8, "height": 8, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 2, "max_depth": 3, "seed": 3},
  "materials": {"a": {"type": "fbrdf", "file": "a.fbrdf"}},
  "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.8, "material": "a"}],
  "environment": {"type": "studio"}
})";
  for (const std::string input : {"plastic.binary", "gold_rgb.bsdf"})
    for (const std::string preset : {"paper", "tiny", "default", "fine"}) {
      INFO(input << " with " << preset);
      auto fit = test::run_facet({"fit", input, "-o", "a.fbrdf", "--preset", preset, "--validation-pairs", "2048"}, dir);
      INFO(fit.err);
      REQUIRE(fit.status == 0);
      CHECK_THAT(fit.out, Contains("ratio") && Contains(" peak ") && Contains(">80 deg") && Contains("bound") &&
                              Contains(": ok"));
      CHECK_THAT(fit.out, Contains("bytes that hold the 3 bands fitted"));
      auto info = test::run_facet({"info", "a.fbrdf"}, dir);
      CHECK_THAT(info.out, Contains("RGB"));
      auto r = test::run_facet({"render", "scene.json", "-o", "img", "--threads", "2"}, dir);
      INFO(r.err);
      REQUIRE(r.status == 0);
      render::Image img = render::read_image(dir + "/img.exr");
      bool finite = true, lit = false;
      for (float v : img.pixels) {
        finite &= std::isfinite(v);
        lit |= v > 0;
      }
      CHECK(finite);
      CHECK(lit);
    }
}

TEST_CASE("facet fit: checks that cannot pass come before the fit, an existing .fbrdf survives", "[app]") {
  std::string dir = test::scratch_dir("cli_fit_prechecks");
  auto m = test::run_facet({"measure", "--model", "ggx_conductor", "--param", "alpha=0.3", "--preset", "small",
                            "--isotropic", "-o", "gold.bsdf"}, dir);
  REQUIRE(m.status == 0);
  test::write_bytes(dir + "/old.fbrdf", "an existing output");
  test::write_bytes(dir + "/blocker", "a file where the report folder should go");
  // The report folder cannot be made: fails at once, old.fbrdf untouched.
  auto r = test::run_facet({"fit", "gold.bsdf", "-o", "old.fbrdf", "--report", "blocker/rep"}, dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("blocker/rep") && Contains("report folder"));
  CHECK_THAT(r.err, !Contains("Fitting"));
  // A wavelength range outside the data's bands: named, before any work.
  auto l = test::run_facet({"fit", "gold.bsdf", "-o", "old.fbrdf", "--lambda-min", "1200", "--lambda-max", "1300"}, dir);
  CHECK(l.status != 0);
  CHECK_THAT(l.err, Contains("gold.bsdf") && Contains("1200") && Contains("outside the data's bands"));
  std::ifstream in(dir + "/old.fbrdf");
  std::string content((std::istreambuf_iterator<char>(in)), {});
  CHECK(content == "an existing output");
  CHECK(test::folder_entries(dir) == Strings{"blocker", "gold.bsdf", "old.fbrdf"});
}

TEST_CASE("facet fit --target-error: the smallest preset that meets it, or nothing written", "[app]") {
  std::string dir = test::scratch_dir("cli_fit_target");
  const std::vector<std::string> model = {"fit", "--model", "ggx_conductor", "--param", "alpha=0.3", "--param",
                                          "metal=gold", "--wavelengths", "550", "--validation-pairs", "4000"};
  SECTION("a loose target: tiny, the first on the ladder") {
    auto args = model;
    for (const char* s : {"--target-error", "10", "-o", "t.fbrdf"}) args.push_back(s);
    auto r = test::run_facet(args, dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.err, Catch::Contains("preset tiny") && !Catch::Contains("preset default"));
    auto info = test::run_facet({"info", "t.fbrdf"}, dir);
    CHECK_THAT(info.out, Catch::Contains("preset      tiny"));
  }
  SECTION("a target no preset meets: fails naming each preset's error, writes nothing") {
    auto args = model;
    for (const char* s : {"--target-error", "1e-6", "-o", "none.fbrdf"}) args.push_back(s);
    auto r = test::run_facet(args, dir);
    CHECK(r.status != 0);
    CHECK_THAT(r.err, Catch::Contains("no preset reaches it") && Catch::Contains("tiny") &&
                          Catch::Contains("default") && Catch::Contains("fine"));
    CHECK_FALSE(std::filesystem::exists(dir + "/none.fbrdf"));
  }
  SECTION("--target-error and --preset together are refused") {
    auto args = model;
    for (const char* s : {"--target-error", "0.1", "--preset", "fine", "-o", "x.fbrdf"}) args.push_back(s);
    auto r = test::run_facet(args, dir);
    CHECK(r.status != 0);
    CHECK_THAT(r.err, Catch::Contains("--target-error") && Catch::Contains("--preset"));
  }
}
