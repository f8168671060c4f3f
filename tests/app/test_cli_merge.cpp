// `facet render --first-sample` and `facet merge` through the executable: two renders of
// disjoint sample ranges merge into the image of one render of all the samples; parts that
// overlap, come from another seed or resolution, or are not facet renders fail naming the
// file and the key, with exit status 1, and write nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "facet_cli.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

namespace {

/// 8×8 pixels, a diffuse sphere in the studio sky, seed 3.
void write_scene(const std::string& path) {
  std::ofstream(path) << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 8, "height": 8, "exposure": 1},
  "integrator": {"spp": 2, "max_depth": 3, "seed": 3},
  "materials": {"m": {"type": "diffuse", "reflectance": [0.6, 0.5, 0.3]}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
}

test::CliResult render_cli(const std::string& dir, const std::string& out, const Strings& extra) {
  Strings args{"render", "scene.json", "-o", out};
  args.insert(args.end(), extra.begin(), extra.end());
  auto r = test::run_facet(args, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  return r;
}

}  // namespace

TEST_CASE("facet render --first-sample twice then facet merge: the image of one render", "[app]") {
  std::string dir = test::scratch_dir("cli_merge");
  write_scene(dir + "/scene.json");
  render_cli(dir, "a", {"--spp", "3"});
  render_cli(dir, "b", {"--spp", "3", "--first-sample", "3"});
  render_cli(dir, "full", {"--spp", "6"});
  render::ImageMetadata mb;
  render::read_image(dir + "/b.exr", &mb);
  CHECK(mb["facet:first_sample"] == "3");
  CHECK(mb["facet:sample_ranges"] == "3-6");

  auto m = test::run_facet({"merge", "b.exr", "a.exr", "-o", "merged"}, dir);
  INFO(m.err);
  REQUIRE(m.status == 0);
  CHECK_THAT(m.out, Contains("6 spp (samples 0-6)") && Contains("wrote merged.exr and merged.png"));
  CHECK(test::folder_entries(dir) ==
        Strings{"a.exr", "a.png", "b.exr", "b.png", "full.exr", "full.png", "merged.exr", "merged.png", "scene.json"});

  render::ImageMetadata meta, full_meta;
  render::Image merged = render::read_image(dir + "/merged.exr", &meta);
  render::Image full = render::read_image(dir + "/full.exr", &full_meta);
  CHECK(meta["facet:spp"] == "6");
  CHECK(meta["facet:sample_ranges"] == "0-6");
  CHECK(meta["facet:merged_parts"] == "2");
  CHECK(meta["facet:seed"] == "3");
  CHECK(meta["facet:scene"] == full_meta["facet:scene"]);
  CHECK(meta["facet:exposure"] == "1");
  // The merged mean is the single render's to float rounding: each part's mean is rounded to
  // float (≤ 2^-24 relative), weighted 3/6, and both results are rounded once more, so
  // |Δ| ≤ 2^-24·(max part |mean| + 2|mean|); 2^-21·(|a| + |b| + |full|) bounds that with room
  // (the renderer test derives the full bound, variance included).
  render::Image a = render::read_image(dir + "/a.exr"), b = render::read_image(dir + "/b.exr");
  REQUIRE(merged.pixels.size() == full.pixels.size());
  for (size_t i = 0; i < full.pixels.size(); ++i) {
    double bound = 0x1p-21 * (std::abs(a.pixels[i]) + std::abs(b.pixels[i]) + std::abs(full.pixels[i]));
    CHECK(std::abs(merged.pixels[i] - full.pixels[i]) <= bound);
  }
  // The PNG is the same tone mapping of (nearly) the same image: within one 8-bit step.
  render::Image png_m = render::read_image(dir + "/merged.png"), png_f = render::read_image(dir + "/full.png");
  for (size_t i = 0; i < png_f.pixels.size(); ++i) CHECK(std::abs(png_m.pixels[i] - png_f.pixels[i]) <= 1.5f / 255);
}

TEST_CASE("facet merge: parts that do not belong together fail naming the file and write nothing", "[app]") {
  std::string dir = test::scratch_dir("cli_merge_bad");
  write_scene(dir + "/scene.json");
  // The fixtures, rendered once (each run of the executable costs a start-up).
  render_cli(dir, "a", {"--spp", "2"});
  render_cli(dir, "overlap", {"--spp", "2", "--first-sample", "1"});
  render_cli(dir, "seed", {"--spp", "2", "--first-sample", "2", "--seed", "4"});
  render_cli(dir, "narrow", {"--spp", "2", "--first-sample", "2", "--width", "6"});
  render::Image img(8, 8, 3);
  render::write_exr(dir + "/plain.exr", img);
  struct Case {
    const char* what;
    Strings inputs, expect;
  };
  const Case cases[] = {
      {"overlapping sample ranges", {"a.exr", "overlap.exr"}, {"a.exr", "overlap.exr", "overlap: samples"}},
      {"the same part twice", {"a.exr", "a.exr"}, {"a.exr", "overlap"}},
      {"another seed", {"a.exr", "seed.exr"}, {"seed.exr", "facet:seed", "'4'", "a.exr", "'3'"}},
      {"another resolution", {"a.exr", "narrow.exr"}, {"narrow.exr", "resolution 6×8", "a.exr"}},
      {"an EXR without facet's metadata", {"a.exr", "plain.exr"}, {"plain.exr", "variance.R", "not a render EXR"}},
      {"a PNG", {"a.exr", "a.png"}, {"a.png", "not a render EXR"}},
      {"a missing file", {"a.exr", "none.exr"}, {"none.exr", "no such file"}},
  };
  const Strings before = test::folder_entries(dir);
  for (const Case& c : cases) {
    Strings args{"merge"};
    args.insert(args.end(), c.inputs.begin(), c.inputs.end());
    args.insert(args.end(), {"-o", "merged"});
    auto r = test::run_facet(args, dir);
    INFO(c.what << ": " << r.err);
    CHECK(r.status == 1);
    for (const auto& e : c.expect) CHECK_THAT(r.err, Contains(e));
    CHECK(test::folder_entries(dir) == before);  // no merged.exr, merged.png or temporary
  }
}

TEST_CASE("facet merge: no inputs or no -o is a usage error", "[app]") {
  std::string dir = test::scratch_dir("cli_merge_usage");
  CHECK(test::run_facet({"merge", "-o", "x"}, dir).status != 0);
  CHECK(test::run_facet({"merge", "a.exr"}, dir).status != 0);
  CHECK(test::folder_entries(dir).empty());
}
