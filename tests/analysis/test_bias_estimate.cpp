// The compression error apart from noise (analysis/compare/bias_estimate.h), first on synthetic
// noisy images whose bias is known exactly, then on renders: a measured file against itself
// with another seed reads zero, a known 10 % scale error reads 10 %, and the estimate does not
// depend on the spp it is measured at — each within the interval the estimate states. Seeds
// are fixed, so every check is deterministic; the thresholds are 3 standard errors (a check
// that passes at its seed would fail at about 0.3 % of seeds, were the estimate right).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_tables.h"
#include "renderer/render_test_util.h"
#include "analysis/compare/bias_estimate.h"
#include "analysis/compare/compare_report.h"
#include "analysis/compare/heatmap.h"

using namespace facet;
using namespace facet::analysis;
using namespace facet::render;

namespace {

// A synthetic render: each pixel's samples are exponential with mean `value(x, y)` (skewed,
// like path-traced samples), RGB all equal so that Y = the sample.
struct Synthetic {
  Image mean, variance, luminance_variance;
  int64_t spp;
};
template <class F>
Synthetic synthetic(int w, int h, int spp, uint64_t seed, F value) {
  Synthetic s{Image(w, h, 3), Image(w, h, 3), Image(w, h, 1), spp};
  std::mt19937_64 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::exponential_distribution<double> e(1.0 / value(x, y));
      double sum = 0, sum2 = 0;
      for (int k = 0; k < spp; ++k) {
        double v = e(rng);
        sum += v;
        sum2 += v * v;
      }
      double m = sum / spp, var = (sum2 - spp * m * m) / (spp - 1);
      for (int c = 0; c < 3; ++c) {
        s.mean.at(x, y)[c] = float(m);
        s.variance.at(x, y)[c] = float(var);
      }
      s.luminance_variance.at(x, y)[0] = float(var);
    }
  return s;
}

NoisyLuminance noisy(const Synthetic& s, const std::string& name, bool with_y = true) {
  return noisy_luminance({name, &s.mean, &s.variance, with_y ? &s.luminance_variance : nullptr, s.spp});
}

NoisyLuminance noisy(const RenderResult& r, const std::string& name) {
  return noisy_luminance({name, &r.image, &r.variance, &r.luminance_variance, r.spp});
}

// |estimate − expected| within 3 standard errors, on the mean-square scale.
void check_reads(const BiasStats& s, double expected_rms) {
  INFO("compression error " << s.bias_rms() << " [" << s.bias_rms_lo() << ", " << s.bias_rms_hi() << "], mean square "
                            << s.bias_ms << " ± " << s.bias_ms_se << "; expected rms " << expected_rms
                            << "; observed " << s.observed_rms() << ", noise " << s.noise_rms());
  CHECK(std::abs(s.bias_ms - expected_rms * expected_rms) <= 3 * s.bias_ms_se);
}

std::vector<uint8_t> all_pixels(int w, int h) { return std::vector<uint8_t>(size_t(w) * h, 1); }

// A scene: one sphere of `material` under a uniform environment, seen whole.
std::string sphere_scene(const std::string& dir, const std::string& name, const std::string& material, int spp,
                         int seed) {
  return test::write_scene(dir, name, R"({
    "camera": {"position": [0, 0, 3.2], "look_at": [0, 0, 0], "fov": 30},
    "film": {"width": 32, "height": 32, "lambda_min": 400, "lambda_max": 700},
    "integrator": {"spp": )" + std::to_string(spp) + R"(, "max_depth": 4, "seed": )" + std::to_string(seed) + R"(},
    "materials": {"m": )" + material + R"(},
    "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.8, "material": "m", "tangent": [1, 0, 0]}],
    "environment": {"type": "constant", "radiance": 1.0}
  })");
}

// Object pixels: every sample of the pixel hit the sphere (edge pixels, which mix in the
// environment, would dilute a relative scale error), in a render of its own seed: a mask taken
// from A or B would select edge pixels by their own noise (all 16 samples of a pixel with 90 %
// coverage hit the sphere 19 % of the time), a bias the estimate rightly reports.
std::vector<uint8_t> full_coverage(const RenderResult& r) {
  std::vector<uint8_t> m(r.mask.pixel_count());
  size_t n = 0;
  for (size_t i = 0; i < m.size(); ++i) n += m[i] = r.mask.pixels[i] >= 1.f;
  REQUIRE(n > 200);
  return m;
}

}  // namespace

TEST_CASE("bias estimate on synthetic noise: zero bias reads zero, a known bias reads itself") {
  const int w = 96, h = 96;
  // A smooth image from 0.2 to 1.2: its relative noise varies over the image.
  auto value = [](int x, int y) { return 0.2 + std::pow(std::sin(0.05 * x + 0.03 * y), 2.0); };
  const Synthetic a = synthetic(w, h, 16, 1, value);
  const double floor = 0.01;

  SECTION("the same image with other samples: zero within the interval") {
    const Synthetic b = synthetic(w, h, 64, 2, value);
    BiasResult r = estimate_bias(noisy(a, "A"), noisy(b, "B"), all_pixels(w, h), {}, floor);
    check_reads(r.all, 0.0);
    // The observed difference is all noise: its mean square is the noise's to ~1 %.
    CHECK(r.all.observed_ms == Approx(r.all.noise_ms).epsilon(0.05));
    CHECK(r.all.noise_rms() > 0.1);  // the test has noise to remove (16 spp of exponential samples)
  }
  SECTION("B = 1.1 A: 10 %, not the observed figure") {
    const Synthetic b = synthetic(w, h, 64, 3, [&](int x, int y) { return 1.1 * value(x, y); });
    BiasResult r = estimate_bias(noisy(a, "A"), noisy(b, "B"), all_pixels(w, h), {}, floor);
    // E[z] = b² E[1/r²] with r the mean of 8 noisy neighbours: E[1/r²] ≈ (1 + 3·cv²/8)/a² with
    // cv = 1/√16 the relative noise of one pixel (exponential samples): +2.3 % in the mean square.
    check_reads(r.all, 0.1 * std::sqrt(1.0 + 3.0 / 16 / 8));
    CHECK(r.all.observed_rms() > 0.2);  // without the correction it would read > 2× too much
    CHECK(r.all.significant());
  }
  SECTION("a bias on one half only: the split and the maps locate it") {
    const Synthetic b = synthetic(w, h, 64, 4, [&](int x, int y) { return (x < w / 2 ? 1.0 : 1.3) * value(x, y); });
    std::vector<uint8_t> right(size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) right[size_t(y) * w + x] = x >= w / 2;
    BiasResult r = estimate_bias(noisy(a, "A"), noisy(b, "B"), all_pixels(w, h), right, floor);
    REQUIRE(r.near_grazing);
    // Right half: 30 % (with the 1 + 3cv²/8 of above, and the column next to the split whose
    // neighbours reach into the other half a little: within the 3 se).
    check_reads(*r.near_grazing, 0.3 * std::sqrt(1.0 + 3.0 / 16 / 8));
    check_reads(*r.rest, 0.0);
    // Maps: 5×5 windows well inside each half.
    double left_map = 0, right_map = 0;
    int nl = 0, nr = 0;
    for (int y = 4; y < h - 4; ++y)
      for (int x = 4; x < w - 4; ++x) {
        if (std::abs(x - w / 2) < 4) continue;
        (x < w / 2 ? left_map : right_map) += r.bias_map[size_t(y) * w + x];
        ++(x < w / 2 ? nl : nr);
      }
    CHECK(right_map / nr == Approx(0.3).epsilon(0.1));
    CHECK(left_map / nl < 0.1);  // the positive part of noise around zero, not 30 %
  }
  SECTION("without variance.Y the RGB bound overestimates the noise, so the error reads low") {
    // Here R = G = B, so the full-correlation bound is exact: the same figures.
    const Synthetic b = synthetic(w, h, 64, 3, [&](int x, int y) { return 1.1 * value(x, y); });
    BiasResult exact = estimate_bias(noisy(a, "A"), noisy(b, "B"), all_pixels(w, h), {}, floor);
    BiasResult bound = estimate_bias(noisy(a, "A", false), noisy(b, "B", false), all_pixels(w, h), {}, floor);
    CHECK_FALSE(bound.exact_variance);
    CHECK(bound.all.bias_ms == Approx(exact.all.bias_ms).epsilon(1e-4));
  }
}

TEST_CASE("bias estimate: bad input is refused naming the render") {
  const Synthetic a = synthetic(8, 8, 4, 1, [](int, int) { return 1.0; });
  Synthetic b = synthetic(8, 8, 4, 2, [](int, int) { return 1.0; });
  CHECK_THROWS_WITH(estimate_bias(noisy(a, "A.exr"), noisy(a, "B.exr"), std::vector<uint8_t>(64, 0), {}, 0.1),
                    Catch::Contains("no pixel"));
  b.mean.at(3, 3)[1] = std::nanf("");
  CHECK_THROWS_WITH(noisy(b, "B.exr"), Catch::Contains("B.exr") && Catch::Contains("(3, 3)"));
  const Synthetic c = synthetic(4, 8, 4, 2, [](int, int) { return 1.0; });
  CHECK_THROWS_WITH(estimate_bias(noisy(a, "A.exr"), noisy(c, "C.exr"), all_pixels(8, 8), {}, 0.1),
                    Catch::Contains("C.exr"));
}

TEST_CASE("independent renders: another seed or disjoint samples are, a shared seed and samples are not") {
  std::string why;
  CHECK(independent_renders({{"facet:seed", "1"}, {"facet:sample_ranges", "0-8"}},
                            {{"facet:seed", "2"}, {"facet:sample_ranges", "0-8"}}, &why));
  CHECK(independent_renders({{"facet:seed", "1"}, {"facet:sample_ranges", "0-8"}},
                            {{"facet:seed", "1"}, {"facet:sample_ranges", "8-16"}}, &why));
  CHECK_FALSE(independent_renders({{"facet:seed", "1"}, {"facet:sample_ranges", "0-8"}},
                                  {{"facet:seed", "1"}, {"facet:sample_ranges", "4-12"}}, &why));
  CHECK_THAT(why, Catch::Contains("correlated") && Catch::Contains("--seed"));
}

TEST_CASE("bias estimate on renders: itself at another seed reads zero, a 10 % scale error reads 10 %") {
  std::string dir = test::scratch_dir("bias_renders");
  // A convex diffuse sphere under a uniform environment of radiance 1 has radiance ρ exactly
  // (no interreflection), so reflectance 0.55 against 0.5 is a 10 % error at every pixel.
  RenderResult a = render::render(load_scene(sphere_scene(dir, "a.json", R"({"type": "diffuse", "reflectance": 0.5})", 16, 1)),
                                  test::quiet());
  RenderResult a2 = render::render(load_scene(sphere_scene(dir, "a2.json", R"({"type": "diffuse", "reflectance": 0.5})", 64, 2)),
                                   test::quiet());
  RenderResult b = render::render(load_scene(sphere_scene(dir, "b.json", R"({"type": "diffuse", "reflectance": 0.55})", 64, 3)),
                                  test::quiet());
  const std::vector<uint8_t> mask = full_coverage(render::render(
      load_scene(sphere_scene(dir, "mask.json", R"({"type": "diffuse", "reflectance": 0.5})", 64, 99)), test::quiet()));
  BiasResult self = estimate_bias(noisy(a, "a"), noisy(a2, "a2"), mask, {}, 0.01);
  check_reads(self.all, 0.0);
  BiasResult scaled = estimate_bias(noisy(a, "a"), noisy(b, "b"), mask, {}, 0.01);
  // The neighbour normalisation's 1 + 3cv²/8 is far below 3 se here (cv of one 16-spp pixel ≈ 0.1).
  check_reads(scaled.all, 0.1);
  CHECK(scaled.all.significant());
  CHECK(scaled.exact_variance);

  SECTION("the maps and their figure") {
    HeatmapScale s = auto_scale(0.15, false);
    std::string png = dir + "/maps.png";
    write_bias_maps_png(png, scaled, s);
    CHECK(std::filesystem::file_size(png) > 1000);
    CHECK_THAT(bias_markdown_table(scaled), Catch::Contains("| object |"));
  }
}

TEST_CASE("bias estimate on renders: a measured file read at 8 and 32 spp gives one compression error") {
  std::string dir = test::scratch_dir("bias_spp");
  BrdfPtr model = make_model("ggx_conductor", ModelParams::parse({"alpha=0.4", "metal=gold"}, "test"));
  AcquisitionSettings acq = acquisition_preset("small", false, true);
  acq.progress = false;
  write_rgl_file(dir + "/gold.bsdf", acquire_rgl(*model, acq));
  // "Compressed" stands in for a model that differs from the measured file by a spatially varying
  // amount: an analytic GGX of another roughness.
  const std::string measured = R"({"type": "measured", "file": "gold.bsdf"})";
  const std::string other = R"({"type": "ggx_conductor", "alpha": 0.3, "metal": "gold"})";
  RenderResult truth = render::render(load_scene(sphere_scene(dir, "t.json", measured, 128, 1)), test::quiet());
  RenderResult m8 = render::render(load_scene(sphere_scene(dir, "m8.json", measured, 8, 2)), test::quiet());
  RenderResult b8 = render::render(load_scene(sphere_scene(dir, "b8.json", other, 8, 3)), test::quiet());
  RenderResult b32 = render::render(load_scene(sphere_scene(dir, "b32.json", other, 32, 4)), test::quiet());
  const std::vector<uint8_t> mask =
      full_coverage(render::render(load_scene(sphere_scene(dir, "mask.json", other, 64, 99)), test::quiet()));
  const NoisyLuminance t = noisy(truth, "truth");
  BiasResult self = estimate_bias(t, noisy(m8, "m8"), mask, {}, 0.01);
  check_reads(self.all, 0.0);
  BiasResult e8 = estimate_bias(t, noisy(b8, "b8"), mask, {}, 0.01);
  BiasResult e32 = estimate_bias(t, noisy(b32, "b32"), mask, {}, 0.01);
  // Both estimate the same mean square: their difference within 3 combined standard errors
  // (the two share the truth render's noise, which makes them agree better, not worse).
  INFO("8 spp: " << e8.all.bias_rms() << " ± ms " << e8.all.bias_ms_se << ", 32 spp: " << e32.all.bias_rms() << " ± ms "
                 << e32.all.bias_ms_se << " (observed " << e8.all.observed_rms() << ", " << e32.all.observed_rms() << ")");
  CHECK(std::abs(e8.all.bias_ms - e32.all.bias_ms) <= 3 * std::hypot(e8.all.bias_ms_se, e32.all.bias_ms_se));
  CHECK(e32.all.significant());
  // The observed figures differ (noise 4× apart in variance), the estimates do not.
  CHECK(e8.all.observed_ms > e32.all.observed_ms);
}
