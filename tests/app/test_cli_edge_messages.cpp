// Issue 22, item 4, from the malformed-input catalogue (tests/catalogue/): refusals that named
// the file but not what was wrong, or came after the work. `facet info` of a file that is no
// measured format says what its first bytes hold; `facet export` and `facet measure` refuse an
// output that is a folder (or cannot be written) before they read or measure anything.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
namespace fs = std::filesystem;

TEST_CASE("facet info of a file of neither measured format says what was expected and what it holds", "[app]") {
  std::string dir = test::scratch_dir("edge_unknown_format");
  test::write_bytes(dir + "/zero.binary", std::string(76, '\0'));  // MERL dimensions 0 x 0 x 0
  test::write_bytes(dir + "/short.bsdf", "tens");
  auto r = test::run_facet({"info", "zero.binary"}, dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("zero.binary") && Contains("expected an RGL tensor file") && Contains("0 x 0 x 0"));
  r = test::run_facet({"info", "short.bsdf"}, dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("short.bsdf") && Contains("only 4 bytes"));
  r = test::run_facet({"eval", "zero.binary"}, dir);
  CHECK_THAT(r.err, Contains("zero.binary") && Contains("0 x 0 x 0"));
}

TEST_CASE("facet export and facet measure refuse an output folder before the work, naming -o", "[app]") {
  std::string dir = test::scratch_dir("edge_output_folder");
  fs::create_directories(dir + "/out.bsdf");
  auto m = test::run_facet({"measure", "--model", "lambertian", "--preset", "small", "--isotropic", "-o", "m.bsdf"}, dir);
  REQUIRE(m.status == 0);
  auto r = test::run_facet({"export", "m.bsdf", "-o", "out.bsdf"}, dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("-o") && Contains("out.bsdf") && Contains("is a folder"));
  r = test::run_facet({"measure", "--model", "lambertian", "--preset", "small", "-o", "out.bsdf"}, dir);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains("-o") && Contains("out.bsdf") && Contains("is a folder"));
  CHECK(test::folder_entries(dir) == std::vector<std::string>{"m.bsdf", "out.bsdf"});
}
