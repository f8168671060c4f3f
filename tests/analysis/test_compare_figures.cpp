// Heatmaps, figures and plots (analysis/compare/colormap.h, heatmap.h, plot.h, gnuplot.h):
// the colour of a pixel maps back to its error, the colour bar shows the same ramp, files are
// written whole (or not at all), and a missing or failing gnuplot is a clear error.
// gnuplot-nox is installed by ./scripts/setup-deps.sh.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "brdf/util/error.h"
#include "analysis/compare/colormap.h"
#include "analysis/compare/gnuplot.h"
#include "analysis/compare/heatmap.h"
#include "analysis/compare/plot.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::analysis;
using namespace facet::render;
namespace fs = std::filesystem;

namespace {

// 8-bit PNG values are within 0.5/255 of the computed colour; cairo may blend a pixel with
// its neighbour only at panel edges, so pixels sampled in the middle of uniform blocks agree
// to 1.5/255.
constexpr float kByteTol = 1.5f / 255.f;

float lum(const Rgb& c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

void check_colour(const float* got, const Rgb& want, float tol) {
  for (int c = 0; c < 3; ++c) CHECK(got[c] == Approx(want[c]).margin(tol));
}

// 60 × 40 comparison: four 30 × 20 quadrants with errors 0.05, 0.10, 0.15 and (top left)
// background.
CompareResult quadrants() {
  Image a(60, 40, 4), b(60, 40, 4);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x) {
      int q = (y >= 20) * 2 + (x >= 30);
      float e = 0.05f * q;
      for (int c = 0; c < 3; ++c) a.at(x, y)[c] = 0.6f, b.at(x, y)[c] = 0.6f * (1 + e);
      a.at(x, y)[3] = b.at(x, y)[3] = q == 0 ? 0.f : 1.f;
    }
  CompareOptions o;
  o.reference_name = "ref.exr";
  o.compressed_name = "cmp.exr";
  return compare_images(a, b, o);
}

size_t files_in(const std::string& dir) {
  size_t n = 0;
  for (auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

struct EnvGuard {  // set an environment variable for one scope
  std::string name;
  EnvGuard(const char* n, const char* v) : name(n) { setenv(n, v, 1); }
  ~EnvGuard() { unsetenv(name.c_str()); }
};

}  // namespace

TEST_CASE("viridis is ordered in lightness and matches its table at the ends", "[compare]") {
  check_colour(viridis(0.0).data(), {0.267004f, 0.004874f, 0.329415f}, 1e-6f);
  check_colour(viridis(1.0).data(), {0.993248f, 0.906157f, 0.143936f}, 1e-6f);
  check_colour(viridis(-1.0).data(), viridis(0.0), 0.f);
  check_colour(viridis(std::nan("")).data(), viridis(0.0), 0.f);
  check_colour(viridis(128 / 255.0).data(), {0.127568f, 0.566949f, 0.550556f}, 1e-6f);
  // A perceptually ordered ramp: luminance rises strictly from one end to the other.
  for (int i = 1; i <= 100; ++i) CHECK(lum(viridis(i / 100.0)) > lum(viridis((i - 1) / 100.0)));
}

TEST_CASE("heatmap scales: linear, logarithmic, rounded tops", "[compare]") {
  HeatmapScale lin = linear_scale(0.2);
  CHECK(lin.to_unit(0.05) == Approx(0.25));
  CHECK(lin.to_unit(0.5) == 1.0);
  CHECK(lin.to_unit(-1.0) == 0.0);
  HeatmapScale lg = log_scale(0.1, 2);
  CHECK(lg.lo == Approx(0.001));
  CHECK(lg.to_unit(0.01) == Approx(0.5));
  CHECK(lg.to_unit(0.0) == 0.0);
  CHECK(nice_ceil(0.093) == Approx(0.1));
  CHECK(nice_ceil(0.11) == Approx(0.15));
  CHECK(nice_ceil(0.2635) == Approx(0.3));
  CHECK(nice_ceil(0.00701) == Approx(0.008));
  CHECK(nice_ceil(0.21) == Approx(0.25));
  CHECK(nice_ceil(0.45) == Approx(0.5));
  CHECK(nice_ceil(0.2) == Approx(0.2));
  CHECK(auto_scale(0.137, false).hi == Approx(0.15));
  CHECK(auto_scale(0.137, true, 3).lo == Approx(0.00015));
  CHECK(auto_scale(0.0, false).hi == Approx(0.01));
  auto near = [](std::vector<double> got, std::vector<double> want) {
    if (got.size() != want.size()) return false;
    for (size_t i = 0; i < got.size(); ++i)
      if (std::fabs(got[i] - want[i]) > 1e-12) return false;
    return true;
  };
  CHECK(near(linear_scale(0.2).ticks(), {0, 0.05, 0.1, 0.15, 0.2}));
  CHECK(near(linear_scale(0.18).ticks(), {0, 0.05, 0.1, 0.15, 0.18}));  // the top is labelled
  CHECK(near(linear_scale(0.16).ticks(), {0, 0.05, 0.1, 0.16}));        // 0.15 too close to it
  CHECK(near(log_scale(0.3, 2).ticks(), {0.003, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3}));
  CHECK_THROWS_AS(linear_scale(0.0), Error);
  CHECK_THROWS_AS(log_scale(0.1, 0.0), Error);
}

TEST_CASE("heatmap image: colour maps to the error, background grey", "[compare]") {
  CompareResult r = quadrants();
  HeatmapScale s = linear_scale(0.2);
  Image h = heatmap_image(r, s);
  check_colour(h.at(5, 5), {kBackgroundGrey, kBackgroundGrey, kBackgroundGrey}, 0.f);
  check_colour(h.at(45, 5), viridis(0.25), 1e-5f);
  check_colour(h.at(5, 35), viridis(0.50), 1e-5f);
  check_colour(h.at(45, 35), viridis(0.75), 1e-5f);
}

TEST_CASE("heatmap figure PNG: known pixels, colour bar, nothing half-written", "[compare]") {
  std::string dir = test::scratch_dir("heatmap");
  CompareResult r = quadrants();
  HeatmapScale s = linear_scale(0.2);
  std::string png = dir + "/heat.png";
  write_heatmap_png(png, r, s);
  REQUIRE(fs::exists(png));
  CHECK(files_in(dir) == 1);
  FigureLayout L = figure_layout(60, 40, 1);
  CHECK(L.scale == 7.0);  // 60 px enlarged to at least 400
  Image got = read_image(png);
  REQUIRE(got.width == L.width);
  REQUIRE(got.height == L.height);
  auto at = [&](double ix, double iy) {  // PNG pixel at the centre of image pixel (ix, iy)
    return got.at(int(L.panel_x[0] + (ix + 0.5) * L.scale), int(L.panel_y + (iy + 0.5) * L.scale));
  };
  check_colour(at(10, 10), {kBackgroundGrey, kBackgroundGrey, kBackgroundGrey}, kByteTol);
  check_colour(at(45, 10), viridis(0.25), kByteTol);
  check_colour(at(15, 30), viridis(0.50), kByteTol);
  check_colour(at(45, 30), viridis(0.75), kByteTol);
  // The colour bar shows the same ramp: t from the bottom (0) to the top (1) of the panel
  // height. gnuplot fills it with discrete steps and the PNG pixel sits up to 1 px off, so t
  // is known to ±0.02; viridis changes by at most 2.4 per unit t, hence 0.05 in colour.
  int cx = L.colorbar_x + L.colorbar_w / 2;
  for (double t : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    int y = int(L.panel_y + L.panel_h * (1.0 - t));
    check_colour(got.at(cx, y), viridis(t), 0.05f);
  }
  // Nothing half-written: a failing gnuplot leaves no PNG and no temporary.
  std::string png2 = dir + "/heat2.png";
  {
    EnvGuard g("FACET_GNUPLOT", "/bin/false");
    CHECK_THROWS_WITH(write_heatmap_png(png2, r, s), Catch::Contains("/bin/false") &&
                                                         Catch::Contains("exit status 1"));
  }
  CHECK(!fs::exists(png2));
  CHECK(files_in(dir) == 1);
  CHECK_THROWS_WITH(write_heatmap_png(dir + "/missing/heat.png", r, s), Catch::Contains("does not exist"));
}

TEST_CASE("side-by-side figure: reference | compressed | heatmap", "[compare]") {
  std::string dir = test::scratch_dir("side_by_side");
  Image a(60, 40, 3), b(60, 40, 3);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x)
      for (int c = 0; c < 3; ++c) a.at(x, y)[c] = 0.214f, b.at(x, y)[c] = 0.214f * 1.1f;
  CompareResult r = compare_images(a, b);
  std::string png = dir + "/fig.png";
  write_side_by_side_png(png, a, b, r, linear_scale(0.2), 0.f);
  FigureLayout L = figure_layout(60, 40, 3);
  Image got = read_image(png);
  REQUIRE(got.width == L.width);
  REQUIRE(got.height == L.height);
  auto centre = [&](int k) { return got.at(L.panel_x[k] + L.panel_w / 2, L.panel_y + L.panel_h / 2); };
  float sa = srgb_encode(0.214f), sb = srgb_encode(0.214f * 1.1f);  // tone-mapped alike
  check_colour(centre(0), {sa, sa, sa}, kByteTol);
  check_colour(centre(1), {sb, sb, sb}, kByteTol);
  check_colour(centre(2), viridis(0.5), kByteTol);
  CHECK_THROWS_AS(write_side_by_side_png(png, Image(10, 10, 3), b, r, linear_scale(0.2)), Error);
}

TEST_CASE("error-against-time plot: PNG with its script and data, re-runnable", "[compare]") {
  std::string dir = test::scratch_dir("plot");
  std::string png = dir + "/err_time.png";
  std::vector<PlotSeries> series{{"measured", {0.5, 1.0, 2.1, 4.0}, {0.2, 0.14, 0.1, 0.07}},
                                 {"compressed_1 \"fast\"", {0.2, 0.4, 0.8, 1.6}, {0.25, 0.17, 0.12, 0.09}}};
  write_error_vs_time_plot(png, series);
  Image got = read_image(png);
  CHECK(got.width == 900);
  CHECK(got.height == 600);
  REQUIRE(fs::exists(dir + "/err_time.gp"));
  REQUIRE(fs::exists(dir + "/err_time.dat"));
  CHECK(files_in(dir) == 3);
  // The kept script re-makes the PNG from the kept data.
  fs::remove(png);
  std::string cmd = "cd '" + dir + "' && gnuplot err_time.gp > /dev/null 2>&1";
  CHECK(std::system(cmd.c_str()) == 0);
  CHECK(fs::exists(png));

  LinePlot lp;
  lp.title = "fit error per sweep";
  lp.x_label = "time [s]";
  lp.y_label = "fit error E";
  lp.width = 640;
  lp.height = 400;
  lp.series = {{"E", {0, 1, 2}, {3, 2, 1.5}}};
  write_line_plot(dir + "/fit.png", lp);
  CHECK(read_image(dir + "/fit.png").width == 640);
}

TEST_CASE("bad plot data and a missing gnuplot are errors naming what is wrong", "[compare]") {
  std::string dir = test::scratch_dir("plot_errors");
  std::string png = dir + "/p.png";
  CHECK_THROWS_WITH(write_error_vs_time_plot(png, {{"a", {1, 2}, {0.1, 0.0}}}),
                    Catch::Contains("'a'") && Catch::Contains("y[1]") && Catch::Contains("log"));
  CHECK_THROWS_WITH(write_error_vs_time_plot(png, {{"a", {1, 2}, {0.1}}}), Catch::Contains("'a'"));
  CHECK_THROWS_WITH(write_error_vs_time_plot(png, {{"b", {}, {}}}), Catch::Contains("'b'"));
  CHECK_THROWS_WITH(write_error_vs_time_plot(png, {{"c", {1, NAN}, {1, 1}}}), Catch::Contains("x[1]"));
  CHECK_THROWS_AS(write_error_vs_time_plot(png, {}), Error);
  CHECK(files_in(dir) == 0);
  {
    EnvGuard g("FACET_GNUPLOT", "/nonexistent/gnuplot");
    CHECK_THROWS_WITH(write_error_vs_time_plot(png, {{"a", {1, 2}, {0.1, 0.2}}}),
                      Catch::Contains("/nonexistent/gnuplot") && Catch::Contains("gnuplot-nox"));
  }
  CHECK(!fs::exists(png));
  // A quote in a path is gnuplot's own escape (doubled); a line break cannot be carried.
  CHECK(gnuplot_path("it's.png") == "'it''s.png'");
  CHECK_THROWS_WITH(gnuplot_path("a\nb.png"), Catch::Contains("line break"));
}
