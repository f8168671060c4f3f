// A render split by sample ranges and merged (render_merge.h): [0, 8) + [8, 16) merged equals
// the 16-spp render to float rounding (mean and per-sample variance), whatever the order the
// parts are given in and through a merge of merges; the parts' files carry the metadata and
// the variance layer a merge needs; mismatched parts fail naming the files and the key; the
// sample-range text and the layered EXR round trip.
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <regex>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "brdf/util/error.h"
#include "render_test_util.h"
#include "renderer/image/render_files.h"
#include "renderer/merge/render_merge.h"

using namespace facet;
using namespace facet::render;
using Catch::Contains;

namespace {

/// Two spheres under a small area light and the studio sky: noisy (direct light, bounces,
/// Russian roulette) and fast (20×20).
std::string tiny_scene(const std::string& dir, int width = 20) {
  return test::write_scene(dir, "scene.json", R"({
    "camera": {"position": [0, 0.5, 4], "look_at": [0, 0, 0], "fov": 30},
    "film": {"width": )" + std::to_string(width) + R"(, "height": 20, "exposure": 0.5},
    "integrator": {"spp": 16, "max_depth": 5, "seed": 11},
    "materials": {"a": {"type": "diffuse", "reflectance": [0.7, 0.4, 0.2]},
                  "b": {"type": "diffuse", "reflectance": 0.5}},
    "shapes": [{"type": "sphere", "center": [-0.6, 0, 0], "radius": 0.5, "material": "a"},
               {"type": "sphere", "center": [0.6, 0, 0], "radius": 0.5, "material": "b"},
               {"type": "disk", "center": [0, 2, 1], "normal": [0, -1, -0.3], "radius": 0.3,
                "emission": {"type": "blackbody", "temperature": 5000, "scale": 8}}],
    "environment": {"type": "studio"}
  })");
}

RenderResult render_range(const Scene& s, int first, int spp) {
  RenderOptions o = test::quiet();
  o.first_sample = first;
  o.spp = spp;
  return render::render(s, o);
}

constexpr double kFloatU = 0x1p-24;   // unit roundoff of float
constexpr double kDoubleU = 0x1p-53;  // and of double

/// Bounds on |merged − single| for one pixel channel, from the rounding of both computations.
/// Exact means μ_i of the parts and μ of the whole are sums of the same float samples c.
/// - Mean: each part stores fl(μ_i) (relative error ≤ u_f) and enters the merged mean with
///   weight n_i/n; the merged mean and the single render's are each rounded to float once
///   more (≤ u_f|m| each). The double sums Σc themselves err by ≤ (n−1)·u_d·Σ|c| (recursive
///   summation), and Σ|c| ≤ sqrt(n·Σc²) (Cauchy–Schwarz) with Σc² = (n−1)s² + nμ².
/// - Variance: the single render computes (Σc² − nμ²)/(n−1) in double (cancellation error
///   ≤ ~4·u_d·(Σc² + nμ² + 2|μ|Σ|c|)/(n−1), as much again in each part), then rounds to float.
///   The merge pools M2 = Σ(n_i−1)s_i² + n_a·n_b/n·(m_b − m_a)² from float s_i² (≤ u_f
///   each) and float means: the difference d = m_b − m_a errs by δ ≤ u_f(|m_a| + |m_b|), the
///   term by n_a·n_b/n·(2|d|δ + δ²). One more float rounding of each result (≤ u_f·s²).
/// The bounds below are these first-order sums, doubled for the neglected higher orders.
struct Tolerance {
  double mean, variance;
};
Tolerance merge_tolerance(double na, double ma, double va, double nb, double mb, double vb, double m, double v) {
  double n = na + nb;
  double sum_sq = (n - 1) * v + n * m * m;
  double sum_abs = std::sqrt(n * sum_sq);
  double mean = kFloatU * ((na * std::abs(ma) + nb * std::abs(mb)) / n + 2 * std::abs(m)) +
                2 * kDoubleU * sum_abs;
  double d = std::abs(mb - ma), delta = kFloatU * (std::abs(ma) + std::abs(mb));
  double var = kFloatU * (((na - 1) * va + (nb - 1) * vb) / (n - 1) + 2 * v) +
               na * nb / n * (2 * d * delta + delta * delta) / (n - 1) +
               3 * 4 * kDoubleU * (2 * sum_sq + 2 * std::abs(m) * sum_abs) / (n - 1);
  return {2 * mean, 2 * var};
}

/// Check a merge of a (na samples) and b against the single render, channel by channel.
void check_merge_matches(const RenderResult& a, const RenderResult& b, const Image& mean, const Image& var,
                         const RenderResult& single) {
  REQUIRE(mean.pixels.size() == single.image.pixels.size());
  double worst_mean = 0, worst_var = 0;  // the largest error as a fraction of its bound
  for (size_t i = 0; i < mean.pixels.size(); ++i) {
    Tolerance t = merge_tolerance(a.spp, a.image.pixels[i], a.variance.pixels[i], b.spp, b.image.pixels[i],
                                  b.variance.pixels[i], single.image.pixels[i], single.variance.pixels[i]);
    double em = std::abs(double(mean.pixels[i]) - single.image.pixels[i]);
    double ev = std::abs(double(var.pixels[i]) - single.variance.pixels[i]);
    worst_mean = std::max(worst_mean, t.mean > 0 ? em / t.mean : (em > 0 ? INFINITY : 0.0));
    worst_var = std::max(worst_var, t.variance > 0 ? ev / t.variance : (ev > 0 ? INFINITY : 0.0));
  }
  INFO("worst mean error / bound " << worst_mean << ", worst variance error / bound " << worst_var);
  CHECK(worst_mean <= 1.0);
  CHECK(worst_var <= 1.0);
}

}  // namespace

TEST_CASE("samples 0-8 and 8-16 merge to the 16-spp render: mean and variance to rounding") {
  std::string dir = test::scratch_dir("merge_exact");
  Scene s = load_scene(tiny_scene(dir));
  RenderResult a = render_range(s, 0, 8), b = render_range(s, 8, 8), single = render_range(s, 0, 16);
  CHECK(a.first_sample == 0);
  CHECK(b.first_sample == 8);
  // The second range traces other samples than the first (not the same numbers again).
  CHECK(std::memcmp(a.image.pixels.data(), b.image.pixels.data(), a.image.pixels.size() * sizeof(float)) != 0);
  // The default first sample is 0: the same image bit for bit as an explicit range [0, 8).
  RenderOptions o = test::quiet();
  o.spp = 8;
  RenderResult plain = render::render(s, o);
  CHECK(std::memcmp(plain.image.pixels.data(), a.image.pixels.data(), a.image.pixels.size() * sizeof(float)) == 0);

  write_render_outputs(a, s, dir + "/a");
  write_render_outputs(b, s, dir + "/b");
  ImageMetadata meta;
  read_image(dir + "/b.exr", &meta);
  CHECK(meta["facet:first_sample"] == "8");
  CHECK(meta["facet:sample_ranges"] == "8-16");
  CHECK(meta["facet:exposure"] == "0.5");
  RenderFile bf = read_render_file(dir + "/b.exr");
  CHECK(bf.variance.pixels == b.variance.pixels);  // the variance layer is stored losslessly

  // Given in either order: the parts are pooled in order of first sample.
  MergedRender m = merge_render_files({dir + "/b.exr", dir + "/a.exr"});
  CHECK(m.spp == 16);
  CHECK(m.meta["facet:spp"] == "16");
  CHECK(m.meta["facet:sample_ranges"] == "0-16");
  CHECK(m.meta["facet:first_sample"] == "0");
  CHECK(m.meta["facet:merged_parts"] == "2");
  CHECK(m.meta["facet:seed"] == "11");
  CHECK(m.meta["facet:rays"] == std::to_string(a.rays + b.rays));
  CHECK(m.nan_samples == a.nan_samples + b.nan_samples);
  CHECK(m.exposure == 0.5f);
  check_merge_matches(a, b, m.mean, m.variance, single);
  // The luminance variance (variance.Y) pools alike: each part's Y mean is that of its float
  // RGB means (Y is linear), which the same bounds cover (the weights sum to 1).
  REQUIRE(m.luminance_variance.pixel_count() == single.luminance_variance.pixel_count());
  double worst_y = 0;
  for (size_t p = 0; p < m.luminance_variance.pixel_count(); ++p) {
    Tolerance t = merge_tolerance(a.spp, luminance_of(&a.image.pixels[3 * p]), a.luminance_variance.pixels[p], b.spp,
                                  luminance_of(&b.image.pixels[3 * p]), b.luminance_variance.pixels[p],
                                  luminance_of(&single.image.pixels[3 * p]), single.luminance_variance.pixels[p]);
    double ev = std::abs(double(m.luminance_variance.pixels[p]) - single.luminance_variance.pixels[p]);
    worst_y = std::max(worst_y, t.variance > 0 ? ev / t.variance : (ev > 0 ? INFINITY : 0.0));
  }
  INFO("worst variance.Y error / bound " << worst_y);
  CHECK(worst_y <= 1.0);
  CHECK(bf.luminance_variance.pixels == b.luminance_variance.pixels);

  // The merged files read back as they were pooled.
  write_merged_render(m, dir + "/out/merged");
  RenderFile back = read_render_file(dir + "/out/merged.exr");
  CHECK(back.mean.pixels == m.mean.pixels);
  CHECK(back.variance.pixels == m.variance.pixels);
  CHECK(back.luminance_variance.pixels == m.luminance_variance.pixels);
  CHECK(back.meta["facet:sample_ranges"] == "0-16");
  CHECK(std::filesystem::exists(dir + "/out/merged.png"));
}

TEST_CASE("a merge of merges and uneven, non-adjacent ranges") {
  std::string dir = test::scratch_dir("merge_nested");
  Scene s = load_scene(tiny_scene(dir));
  RenderResult r0 = render_range(s, 0, 3), r1 = render_range(s, 3, 5), r2 = render_range(s, 20, 4);
  write_render_outputs(r0, s, dir + "/r0");
  write_render_outputs(r1, s, dir + "/r1");
  write_render_outputs(r2, s, dir + "/r2");
  // [0, 3) + [20, 24): two ranges with a gap between them, then [3, 8) fills the first gap.
  MergedRender gap = merge_render_files({dir + "/r2.exr", dir + "/r0.exr"});
  CHECK(gap.meta["facet:sample_ranges"] == "0-3,20-24");
  write_merged_render(gap, dir + "/gap");
  MergedRender all = merge_render_files({dir + "/gap.exr", dir + "/r1.exr"});
  CHECK(all.meta["facet:sample_ranges"] == "0-8,20-24");
  CHECK(all.meta["facet:merged_parts"] == "2");
  CHECK(all.spp == 12);
  // The same samples merged flat, in one go: the nesting changes only the rounding. Both pool
  // the same float inputs in double; the nested one also rounds the intermediate [0,3)+[20,24)
  // merge (7 samples of 12) to float. With scale = |m| + s of the whole: its mean is within
  // sqrt(11/7)·s of m, so its rounding moves the final mean by ≤ 7/12·1.26·u_f·scale, plus one
  // final float rounding of each result (≤ 2·u_f·scale): 8·u_f·scale bounds it. Its variance
  // s_g² ≤ 11/6·s² rounds by ≤ u_f·11/6·s², weighted 6/11; the rounded mean perturbs the
  // between-part term n_g·n_1/n·d² by ≤ 2·sqrt(n_g·n_1/n·11·s²)·1.26·u_f·scale/11 ≤ 1.3·u_f·
  // scale²; with the final roundings (2·u_f·s²) that is ≤ 4.3·u_f·scale², bounded by 16·u_f·scale².
  MergedRender flat = merge_render_files({dir + "/r0.exr", dir + "/r1.exr", dir + "/r2.exr"});
  CHECK(flat.meta["facet:sample_ranges"] == "0-8,20-24");
  for (size_t i = 0; i < flat.mean.pixels.size(); ++i) {
    double scale = std::abs(flat.mean.pixels[i]) + std::sqrt(flat.variance.pixels[i]);
    CHECK(std::abs(all.mean.pixels[i] - flat.mean.pixels[i]) <= 8 * kFloatU * scale);
    CHECK(std::abs(all.variance.pixels[i] - flat.variance.pixels[i]) <= 16 * kFloatU * scale * scale);
  }
}

TEST_CASE("merge: mismatched parts fail naming the files and the key") {
  std::string dir = test::scratch_dir("merge_errors");
  Scene s = load_scene(tiny_scene(dir));
  write_render_outputs(render_range(s, 0, 2), s, dir + "/a");
  std::string a = dir + "/a.exr";
  auto fails_with = [&](const std::vector<std::string>& files, const std::vector<std::string>& parts) {
    try {
      merge_render_files(files);
      FAIL("no error");
    } catch (const Error& e) {
      for (const auto& p : parts) CHECK_THAT(std::string(e.what()), Contains(p));
    }
  };
  SECTION("overlapping ranges") {
    write_render_outputs(render_range(s, 1, 2), s, dir + "/b");
    fails_with({a, dir + "/b.exr"}, {"a.exr", "b.exr", "overlap", "[0, 2)", "[1, 3)"});
    fails_with({a, a}, {"a.exr", "overlap"});
  }
  SECTION("another seed") {
    RenderOptions o = test::quiet();
    o.spp = 2;
    o.first_sample = 2;
    o.seed = 12;
    write_render_outputs(render::render(s, o), s, dir + "/b");
    fails_with({a, dir + "/b.exr"}, {"b.exr", "facet:seed", "'12'", "a.exr", "'11'"});
  }
  SECTION("an edited scene file at the same path") {
    // Same path, seed and resolution, but max_depth changed in the file between the jobs.
    std::string text;
    {
      std::ifstream in(s.path);
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::ofstream(s.path) << std::regex_replace(text, std::regex("\"max_depth\": 5"), "\"max_depth\": 6");
    Scene edited = load_scene(s.path);
    write_render_outputs(render_range(edited, 2, 2), edited, dir + "/b");
    fails_with({a, dir + "/b.exr"}, {"b.exr", "facet:scene_hash", "a.exr"});
  }
  SECTION("another resolution") {
    Scene wide = load_scene(tiny_scene(dir, 24));
    write_render_outputs(render_range(wide, 2, 2), wide, dir + "/b");
    fails_with({a, dir + "/b.exr"}, {"b.exr", "resolution 24×20", "a.exr", "20×20"});
  }
  SECTION("an EXR without the metadata, one without the variance layer, a missing file") {
    Image img(20, 20, 3);
    write_exr(dir + "/plain.exr", img);
    fails_with({a, dir + "/plain.exr"}, {"plain.exr", "variance.R"});
    write_exr_layers(dir + "/layers.exr", {{"", &img}, {"variance", &img}}, {{"facet:spp", "2"}});
    fails_with({a, dir + "/layers.exr"}, {"layers.exr", "facet:sample_ranges"});
    write_exr_layers(dir + "/short.exr", {{"", &img}, {"variance", &img}},
                     {{"facet:spp", "3"}, {"facet:sample_ranges", "4-6"}});
    fails_with({a, dir + "/short.exr"}, {"short.exr", "holds 2 samples", "facet:spp is 3"});
    fails_with({a, dir + "/none.exr"}, {"none.exr", "no such file"});
  }
}

TEST_CASE("merge: a NaN in a part's pixels is an error naming the file and the pixel") {
  std::string dir = test::scratch_dir("merge_nan");
  Scene s = load_scene(tiny_scene(dir));
  RenderResult r = render_range(s, 0, 2);
  write_render_outputs(r, s, dir + "/a");
  r.first_sample = 2;
  r.variance.at(3, 4)[1] = std::nanf("");
  write_render_outputs(r, s, dir + "/b");
  CHECK_THROWS_WITH(merge_render_files({dir + "/a.exr", dir + "/b.exr"}),
                    Contains("b.exr") && Contains("pixel (3, 4) channel G"));
}

TEST_CASE("sample ranges: text form joined and checked") {
  CHECK(format_sample_ranges({{8, 16}, {0, 8}, {20, 24}}) == "0-16,20-24");
  CHECK(parse_sample_ranges("0-16,20-24", "x") == std::vector<SampleRange>{{0, 16}, {20, 24}});
  CHECK(parse_sample_ranges("5-6", "x") == std::vector<SampleRange>{{5, 6}});
  for (const char* bad : {"", "8", "8-4", "3-3", "-1-4", "0-8,", "a-b", "0-8;9-10", " 0-8", "0-99999999999999999999"})
    CHECK_THROWS_WITH(parse_sample_ranges(bad, "f.exr: facet:sample_ranges"),
                      Contains("f.exr: facet:sample_ranges") && Contains("BEGIN-END"));
}

TEST_CASE("layered EXR: layers by channel name, read_image sees the unnamed RGB layer") {
  std::string dir = test::scratch_dir("exr_layers");
  Image rgb(3, 2, 3), var(3, 2, 3);
  for (size_t i = 0; i < rgb.pixels.size(); ++i) {
    rgb.pixels[i] = 0.1f * float(i) - 0.3f;
    var.pixels[i] = 1e-7f * float(i * i);
  }
  write_exr_layers(dir + "/l.exr", {{"", &rgb}, {"variance", &var}}, {{"facet:spp", "4"}});
  ImageMetadata meta;
  std::vector<Image> back = read_exr_layers(dir + "/l.exr", {"variance", ""}, &meta);
  CHECK(back[0].pixels == var.pixels);
  CHECK(back[1].pixels == rgb.pixels);
  CHECK(meta["facet:spp"] == "4");
  CHECK(read_image(dir + "/l.exr").pixels == rgb.pixels);  // compare, environment maps
  ImageHeader h = read_image_header(dir + "/l.exr");
  CHECK(h.width == 3);
  CHECK(h.channels.size() == 6);
  CHECK_THROWS_WITH(read_exr_layers(dir + "/l.exr", {"albedo"}), Contains("l.exr") && Contains("albedo.R"));
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);  // no temporary left behind
}

TEST_CASE("render outputs: a stem given with .exr or .png names the same two files") {
  CHECK(render_stem("out/x.exr") == "out/x");
  CHECK(render_stem("out/x.png") == "out/x");
  CHECK(render_stem("out/x") == "out/x");
  CHECK(render_stem("out/x.exr.d/y") == "out/x.exr.d/y");
  CHECK(render_stem(".exr") == ".exr");  // no stem left: kept as given
}
