// `facet pack` and `facet pack --unpack` (brdf/rgl/spectral_pack.h) from the command line: a
// pack that renders, evaluates and unpacks into a plain .bsdf equal to what it decodes to, and
// inputs that cannot be packed refused with the file named, a non-zero exit and nothing written;
// `facet pack --fit` (compress/corrected_fit.h) the same for a corrected fit.
#include <catch2/catch.hpp>

#include <fstream>

#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/tensor_file.h"
#include "compress/corrected_fit.h"
#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;

namespace {
/// A sphere of `material` (scene JSON) rendered in `dir` at 8 x 8: it renders, with no NaN.
void renders_without_nan(const std::string& dir, const std::string& material) {
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 8, "height": 8, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 2, "max_depth": 3, "seed": 3},
  "materials": {"a": )" << material << R"(},
  "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.8, "material": "a"}],
  "environment": {"type": "studio"}
})";
  auto r = test::run_facet({"render", "scene.json", "-o", "img"}, dir);
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK((r.out + r.err).find("0 NaN/Inf") != std::string::npos);
}
}  // namespace

TEST_CASE("facet pack: pack, render, evaluate and unpack a spectral .bsdf", "[app]") {
  const std::string dir = test::scratch_dir("cli_pack");
  auto m = test::run_facet({"measure", "--model", "morpho", "--preset", "small", "-o", "m.bsdf"}, dir);
  REQUIRE(m.status == 0);
  auto p = test::run_facet({"pack", "m.bsdf", "-o", "m.pack.bsdf", "--rank", "4"}, dir);
  INFO(p.err);
  REQUIRE(p.status == 0);
  CHECK(p.out.find("rank 4 of 8 bands") != std::string::npos);
  auto info = test::run_facet({"info", "m.pack.bsdf"}, dir);
  CHECK(info.status == 0);
  CHECK(info.out.find("spectral pack") != std::string::npos);
  // A scene takes it as a measured material.
  renders_without_nan(dir, R"({"type": "measured", "file": "m.pack.bsdf"})");
  // Unpacked: a plain RGL file (no pack fields) whose tables are the pack's, decoded.
  auto u = test::run_facet({"pack", "--unpack", "m.pack.bsdf", "-o", "u.bsdf"}, dir);
  INFO(u.err);
  REQUIRE(u.status == 0);
  TensorFile pf(dir + "/m.pack.bsdf"), uf(dir + "/u.bsdf");
  CHECK(!is_spectral_pack(uf));
  const RglTables a = read_spectral_pack(pf), b = read_rgl_tables(uf);
  CHECK(a.values == b.values);
  CHECK(a.vndf == b.vndf);
  CHECK(a.luminance == b.luminance);
}

TEST_CASE("facet pack: RGB files, packs and plain files given to --unpack are refused, nothing written", "[app]") {
  const std::string dir = test::scratch_dir("cli_pack_bad");
  REQUIRE(test::run_facet({"measure", "--model", "ggx_conductor", "--preset", "small", "--rgb", "-o", "rgb.bsdf"}, dir)
              .status == 0);
  REQUIRE(test::run_facet({"measure", "--model", "morpho", "--preset", "small", "-o", "m.bsdf"}, dir).status == 0);
  REQUIRE(test::run_facet({"pack", "m.bsdf", "-o", "m.pack.bsdf", "--rank", "2"}, dir).status == 0);
  const auto before = test::folder_entries(dir);
  struct Case {
    std::vector<std::string> args;
    const char* names;
  };
  for (const Case& c : {Case{{"pack", "rgb.bsdf", "-o", "x.bsdf"}, "rgb.bsdf"},
                        Case{{"pack", "m.bsdf", "-o", "x.bsdf", "--rank", "9"}, "x.bsdf"},
                        Case{{"pack", "m.pack.bsdf", "-o", "x.bsdf"}, "m.pack.bsdf"},
                        Case{{"pack", "--unpack", "m.bsdf", "-o", "x.bsdf"}, "m.bsdf"}}) {
    auto r = test::run_facet(c.args, dir);
    INFO(c.args[1] << ": " << r.err);
    CHECK(r.status != 0);
    CHECK(r.err.find(c.names) != std::string::npos);
    CHECK(test::folder_entries(dir) == before);
  }
}

TEST_CASE("facet pack --fit: a corrected fit that renders, describes itself and unpacks, and bad inputs refused", "[app]") {
  const std::string dir = test::scratch_dir("cli_pack_corrected");
  REQUIRE(test::run_facet({"measure", "--model", "morpho", "--preset", "small", "-o", "m.bsdf"}, dir).status == 0);
  REQUIRE(test::run_facet({"fit", "m.bsdf", "--preset", "tiny", "-o", "m.fbrdf"}, dir).status == 0);
  auto p = test::run_facet({"pack", "m.bsdf", "--fit", "m.fbrdf", "--correction", "4", "-o", "m.cf.bsdf"}, dir);
  INFO(p.err);
  REQUIRE(p.status == 0);
  CHECK(p.out.find("luminance correction 4 x 4 each") != std::string::npos);
  auto info = test::run_facet({"info", "m.cf.bsdf"}, dir);
  CHECK(info.status == 0);
  CHECK(info.out.find("corrected fit (facet)") != std::string::npos);
  // A scene takes it as an fbrdf material; eval reads it.
  renders_without_nan(dir, R"({"type": "fbrdf", "file": "m.cf.bsdf"})");
  auto u = test::run_facet({"pack", "--unpack", "m.cf.bsdf", "-o", "u.bsdf"}, dir);
  INFO(u.err);
  REQUIRE(u.status == 0);
  CHECK(u.out.find("the corrected fit decoded") != std::string::npos);
  const RglTables a = compress::read_corrected_fit(TensorFile(dir + "/m.cf.bsdf")), b = read_rgl_tables(TensorFile(dir + "/u.bsdf"));
  CHECK(a.values == b.values);
  CHECK(a.vndf == b.vndf);

  // `facet fit --correction` writes one in a single step.
  auto fc = test::run_facet({"fit", "m.bsdf", "--preset", "tiny", "--correction", "4", "-o", "m.fc.bsdf"}, dir);
  INFO(fc.err);
  REQUIRE(fc.status == 0);
  CHECK(fc.out.find("a corrected fit") != std::string::npos);
  CHECK(compress::is_corrected_fit(dir + "/m.fc.bsdf"));
  CHECK(compress::read_corrected_fit(TensorFile(dir + "/m.fc.bsdf")).values.size() == a.values.size());

  const auto before = test::folder_entries(dir);
  struct Case {
    std::vector<std::string> args;
    const char* names;
  };
  for (const Case& c : {Case{{"fit", "m.fbrdf", "--correction", "4", "-o", "x.bsdf"}, "m.fbrdf: not an RGL"},
                        Case{{"fit", "m.bsdf", "--correction", "17", "-o", "x.bsdf"}, "m.bsdf: a correction grid of 17"},
                        Case{{"fit", "--model", "lambertian", "--correction", "4", "-o", "x.bsdf"}, "--correction"},
                        Case{{"pack", "m.bsdf", "--fit", "m.bsdf", "-o", "x.bsdf"}, "m.bsdf: not an .fbrdf"},
                        Case{{"pack", "m.cf.bsdf", "--fit", "m.fbrdf", "-o", "x.bsdf"}, "m.cf.bsdf: already a corrected fit"},
                        Case{{"pack", "m.bsdf", "--fit", "m.fbrdf", "--correction", "32", "-o", "x.bsdf"}, "x.bsdf: a correction grid"},
                        Case{{"pack", "m.bsdf", "--correction", "4", "-o", "x.bsdf"}, "--fit"}}) {
    auto e = test::run_facet(c.args, dir);
    INFO(c.args[1] << ": " << e.err);
    CHECK(e.status != 0);
    CHECK(e.err.find(c.names) != std::string::npos);
    CHECK(test::folder_entries(dir) == before);
  }
}
