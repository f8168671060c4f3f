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
