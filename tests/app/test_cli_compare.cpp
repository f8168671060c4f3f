// `facet compare` through the executable: the documented outputs (statistics table on stdout,
// heatmap PNG, side-by-side PNG, JSON) for image pairs whose errors are known in closed form,
// and bad inputs (size mismatch, a missing file, a file that is no image, a NaN pixel) that
// must fail with the file named and leave nothing behind.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "facet_cli.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

namespace {

/// A smooth RGB ramp whose luminance stays within a factor ~2.5 of its mean everywhere, so no
/// pixel falls below compare's default floor (5 % of the mean) and e = |Yb - Ya| / Ya exactly.
render::Image ramp(int w, int h) {
  render::Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = img.at(x, y);
      p[0] = 0.2f + 0.1f * x;
      p[1] = 0.3f + 0.05f * y;
      p[2] = 0.5f;
    }
  return img;
}

render::Image scaled(render::Image img, float s) {
  for (float& v : img.pixels) v *= s;
  return img;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("facet compare: B = 1.1 A gives a relative error of 10 % at every pixel", "[app]") {
  std::string dir = test::scratch_dir("cli_compare_scaled");
  render::Image a = ramp(8, 6), b = scaled(a, 1.1f);
  render::write_exr(dir + "/A.exr", a);  // float channels: the values round-trip exactly
  render::write_exr(dir + "/B.exr", b);
  auto r = test::run_facet({"compare", "A.exr", "B.exr", "-o", "heat.png", "--side-by-side", "sbs.png",
                            "--json", "stats.json"},
                           dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  // Every documented output, and nothing else (no temporary left over).
  CHECK(test::folder_entries(dir) == Strings{"A.exr", "B.exr", "heat.png", "sbs.png", "stats.json"});
  CHECK(render::read_image(dir + "/heat.png").width > 0);
  CHECK(render::read_image(dir + "/sbs.png").width > 0);
  CHECK_THAT(r.out, Contains("10.00 %"));  // the markdown table, errors in percent

  // Expected statistics in double from A: e = 0.1 at every pixel, Yb - Ya = 0.1 Ya.
  double sum_sq = 0, peak = 0, sum_y = 0;
  for (size_t p = 0; p < a.pixel_count(); ++p) {
    double y = render::luminance(&a.pixels[3 * p]);
    sum_sq += 0.01 * y * y;
    sum_y += y;
    peak = std::max(peak, y);
  }
  const double n = double(a.pixel_count());
  const double rmse = std::sqrt(sum_sq / n);
  // Tolerance: each luminance is a float dot product of floats (a few roundings of relative
  // 2^-24 ≈ 6e-8, and B's channels one more for the ×1.1), so Yb/Ya - 1 is off 0.1 by at
  // most ~1e-6; 1e-5 (absolute on e, relative on RMSE) leaves a tenfold margin.
  nlohmann::json j = read_json(dir + "/stats.json");
  const auto& o = j["object"];
  CHECK(o["count"].get<int>() == 48);  // no alpha, no --mask: every pixel
  for (const char* k : {"mean", "median", "p95", "p99", "max", "relative_rmse"}) {
    INFO(k);
    CHECK(o[k].get<double>() == Approx(0.1).margin(1e-5));
  }
  CHECK(o["rmse"].get<double>() == Approx(rmse).epsilon(1e-5));
  CHECK(o["mean_reference_luminance"].get<double>() == Approx(sum_y / n).epsilon(1e-6));
  // PSNR with the default peak (the largest reference luminance); a 1e-5 relative error in
  // the RMSE moves it by 20 log10(1 + 1e-5) ≈ 1e-4 dB.
  CHECK(o["psnr_db"].get<double>() == Approx(20 * std::log10(peak / rmse)).margin(1e-3));
  CHECK(j["width"].get<int>() == 8);
  CHECK(j["height"].get<int>() == 6);
  CHECK(j["reference"].get<std::string>() == "A.exr");
  CHECK(j["compressed"].get<std::string>() == "B.exr");
}

TEST_CASE("facet compare: identical images give zero error and an infinite PSNR", "[app]") {
  std::string dir = test::scratch_dir("cli_compare_same");
  render::write_exr(dir + "/A.exr", ramp(5, 4));
  render::write_exr(dir + "/B.exr", ramp(5, 4));
  auto r = test::run_facet({"compare", "A.exr", "B.exr", "--json", "stats.json"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto o = read_json(dir + "/stats.json")["object"];
  CHECK(o["count"].get<int>() == 20);
  for (const char* k : {"mean", "median", "max", "rmse", "relative_rmse"}) {
    INFO(k);
    CHECK(o[k].get<double>() == 0.0);  // identical bits: every difference is exactly 0
  }
  CHECK(o["psnr_db"].is_null());  // the JSON form of +inf
}

TEST_CASE("facet compare: bad inputs fail naming the file and write nothing", "[app]") {
  std::string dir = test::scratch_dir("cli_compare_bad");
  render::write_exr(dir + "/A.exr", ramp(8, 6));
  Strings inputs{"A.exr"};
  std::string bad, expect;
  SECTION("sizes differ") {
    render::write_exr(dir + "/small.exr", ramp(8, 4));
    bad = "small.exr";
    expect = "8x4";
  }
  SECTION("a missing file") {
    bad = "missing.exr";
    expect = "not exist";
  }
  SECTION("a text file posing as an image") {
    test::write_bytes(dir + "/text.exr", "this is not an image\n");
    bad = "text.exr";
    expect = "cannot read image";
  }
  SECTION("an image with a NaN pixel") {
    render::Image b = ramp(8, 6);
    b.at(3, 2)[1] = std::numeric_limits<float>::quiet_NaN();
    render::write_exr(dir + "/nan.exr", b);
    bad = "nan.exr";
    expect = "NaN";
  }
  if (std::filesystem::exists(dir + "/" + bad)) inputs.push_back(bad);
  std::sort(inputs.begin(), inputs.end());
  auto r = test::run_facet({"compare", "A.exr", bad, "-o", "heat.png", "--side-by-side", "sbs.png",
                            "--json", "stats.json"},
                           dir);
  INFO(r.err);
  CHECK(r.status != 0);
  CHECK_THAT(r.err, Contains(bad) && Contains(expect));
  CHECK(test::folder_entries(dir) == inputs);  // no output, no temporary
}

TEST_CASE("facet compare: independent renders give the compression error apart from noise", "[app]") {
  // A diffuse sphere under a uniform environment has radiance ρ·L exactly: reflectance 0.55
  // against 0.5 is a 10 % error at every fully covered pixel (edge pixels mix in the
  // environment and read less: the object figure lies between 0 and 10 %).
  std::string dir = test::scratch_dir("cli_compare_bias");
  auto scene = [&](const std::string& name, double rho) {
    std::ofstream(dir + "/" + name) << R"({
      "camera": {"position": [0, 0, 3.2], "look_at": [0, 0, 0], "fov": 30},
      "film": {"width": 24, "height": 24, "lambda_min": 400, "lambda_max": 700},
      "integrator": {"spp": 32, "max_depth": 3, "seed": 1},
      "materials": {"m": {"type": "diffuse", "reflectance": )" << rho << R"(}},
      "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.8, "material": "m"}],
      "environment": {"type": "constant", "radiance": 1.0}
    })";
  };
  scene("a.json", 0.5);
  scene("b.json", 0.55);
  REQUIRE(test::run_facet({"render", "a.json", "-o", "A"}, dir).status == 0);
  REQUIRE(test::run_facet({"render", "b.json", "-o", "Bsame"}, dir).status == 0);
  REQUIRE(test::run_facet({"render", "b.json", "-o", "B", "--seed", "7"}, dir).status == 0);

  SECTION("another seed: the estimate, its figure and its JSON") {
    auto r = test::run_facet({"compare", "A.exr", "B.exr", "--bias-map", "bias.png", "--json", "s.json"}, dir);
    INFO(r.out << r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Contains("Compression error apart from noise") && Contains("variance.Y"));
    CHECK(std::filesystem::file_size(dir + "/bias.png") > 1000);
    nlohmann::json j = read_json(dir + "/s.json");
    const auto& o = j["compression_error"]["object"];
    double lo = o["interval_95"][0].get<double>(), hi = o["interval_95"][1].get<double>();
    // Every object pixel's relative error is ≤ 10 % (edge pixels less), and most are full
    // pixels of the sphere: the estimate lies between 5 % and 10 % within its interval.
    CHECK(hi >= 0.05);
    CHECK(lo <= 0.10);
    CHECK(o["significant"].get<bool>());
    CHECK(o["noise_rms"].get<double>() > 0);
  }
  SECTION("one seed and the same samples: correlated noise, so no estimate — and --bias-map is refused") {
    auto r = test::run_facet({"compare", "A.exr", "Bsame.exr"}, dir);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Contains("correlated") && Contains("--seed"));
    auto refused = test::run_facet({"compare", "A.exr", "Bsame.exr", "--bias-map", "x.png"}, dir);
    CHECK(refused.status != 0);
    CHECK_THAT(refused.err, Contains("--bias-map") && Contains("correlated"));
    CHECK_FALSE(std::filesystem::exists(dir + "/x.png"));
  }
}
