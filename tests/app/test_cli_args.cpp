// Command-line misuse through the executable — no subcommand or an unknown one, an invalid option value, an
// unknown model or parameter, an output the command cannot write — fails with a message that
// names the option, model or file and leaves nothing behind; and `facet run` on a scene
// without measured materials renders the reference only.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

TEST_CASE("facet: misuse of the command line is reported, nothing is written", "[app]") {
  std::string dir = test::scratch_dir("cli_args");
  // Inputs that exist (option values are checked only once the positional files are found).
  test::write_bytes(dir + "/a.exr", "a");
  test::write_bytes(dir + "/b.exr", "b");
  struct Case {
    Strings args;
    Strings expect;
  };
  const std::vector<Case> cases{
      {{}, {"subcommand is required"}},
      {{"frobnicate", "x.bsdf"}, {"unknown command 'frobnicate'", "render"}},
      {{"compare", "--floor", "-1", "a.exr", "b.exr"}, {"--floor", "expected a positive number"}},
      {{"measure", "--model", "lambertian", "-o", "x.txt"}, {"x.txt", "unknown output format '.txt'"}},
      {{"measure", "--model", "nosuch", "-o", "x.bsdf"}, {"unknown model 'nosuch'", "lambertian"}},
      {{"measure", "--model", "lambertian", "--param", "albdo=0.3", "-o", "x.bsdf"}, {"albdo"}},
      {{"fit", "-o", "x.fbrdf"}, {"either an input file or --model"}},
      {{"fit", "--model", "lambertian", "x.bsdf", "-o", "x.fbrdf"}, {"either an input file or --model"}},
      {{"eval", "nothing.fbrdf"}, {"nothing.fbrdf"}},
      {{"run", "nothing.json"}, {"nothing.json"}},
  };
  for (const auto& c : cases) {
    std::string line;
    for (const auto& a : c.args) line += " " + a;
    INFO("facet" << line);
    auto r = test::run_facet(c.args, dir);
    INFO(r.err);
    CHECK(r.status != 0);
    for (const auto& e : c.expect) CHECK_THAT(r.err, Contains(e));
  }
  CHECK(test::folder_entries(dir) == Strings{"a.exr", "b.exr"});
}

TEST_CASE("facet fit into a folder that does not exist: an error naming the output", "[app]") {
  std::string dir = test::scratch_dir("cli_fit_unwritable");
  // One band of an analytic model: the fit itself takes a fraction of a second.
  auto r = test::run_facet({"fit", "--model", "lambertian", "--param", "albedo=0.5", "--wavelengths", "550",
                            "--validation-pairs", "256", "-o", "missing/x.fbrdf"},
                           dir);
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("missing/x.fbrdf"));
  CHECK(test::folder_entries(dir).empty());
}

TEST_CASE("facet run on a scene without measured materials: the reference render only", "[app]") {
  std::string dir = test::scratch_dir("cli_run_analytic");
  std::ofstream(dir + "/scene.json") << R"({
  "film": {"width": 8, "height": 8},
  "integrator": {"spp": 2, "max_depth": 2},
  "materials": {"m": {"type": "diffuse", "reflectance": 0.6}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
  auto r = test::run_facet({"run", "scene.json", "-o", "out"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("out/report.md"));
  for (const char* f : {"reference.exr", "reference.png", "report.md", "report.json"}) {
    INFO(f);
    CHECK(std::filesystem::exists(dir + "/out/" + f));
  }
  CHECK_FALSE(std::filesystem::exists(dir + "/out/cache"));
  CHECK_FALSE(std::filesystem::exists(dir + "/out/compressed.exr"));
}
