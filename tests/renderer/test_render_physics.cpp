// Closed-form renders: the white furnace (a lossless white object in a uniform environment
// renders exactly the environment) and pbrt-v4's integrator test (inside a sphere with
// Kd = 0.5 and Le = 0.5 the radiance is Le / (1 − Kd) = 1 everywhere). Tolerances come from
// the render's own sample variance: a per-pixel Z-test (variance pooled over the object pixels and
// over the background pixels, each group estimating the same value alike; 256 spp so that the skewed per-sample distribution is
// close to normal in the mean) with a Šidák-corrected overall level of 1e-3, and the image
// mean within 5 standard errors. The furnace bunny is flat-shaded: with interpolated shading
// normals a lossless surface is not exactly energy-conserving (directions between the shading
// and the geometric horizon are lost), a known property of shading normals, not of transport.
#include <catch2/catch.hpp>

#include "render_test_util.h"
#include "renderer/lights/studio.h"
#include "renderer/spectrum/color.h"

using namespace facet;
using namespace facet::render;

namespace {

Rgb constant_spectrum_rgb(float v) {
  auto xyz = spectrum_to_xyz([v](float) { return v; });
  return xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2]));
}

void check_against_constant(const RenderResult& r, const Rgb& expected) {
  auto z = test::z_test_pooled(r.image, r.variance, r.spp, expected, 1e-3, &r.mask);
  INFO("max |Z| " << z.max_abs_z << " at pixel " << z.worst_pixel << " channel " << z.worst_channel
                  << " (threshold " << z.threshold << ")");
  CHECK(z.passed());
  for (int k = 0; k < 3; ++k) {
    double sum = 0, var = 0;
    size_t n = r.image.pixel_count();
    for (size_t p = 0; p < n; ++p) {
      sum += r.image.pixels[3 * p + k];
      var += r.variance.pixels[3 * p + k] / r.spp;
    }
    double mean = sum / n, se = std::sqrt(var) / n;
    INFO("channel " << k << ": mean " << mean << " expected " << expected[k] << " ± " << se);
    CHECK(std::abs(mean - expected[k]) < 5 * se + 1e-5);
  }
  CHECK(r.nan_samples == 0);
}

}  // namespace

TEST_CASE("white furnace: a lossless white bunny in a uniform environment vanishes") {
  std::string dir = test::scratch_dir("furnace");
  std::string scene = test::write_scene(dir, "furnace.json", R"({
    "camera": {"position": [0, 0.5, 2.5], "look_at": [0, 0.45, 0], "fov": 30},
    "film": {"width": 32, "height": 32},
    "integrator": {"spp": 256, "max_depth": 64, "rr_depth": 64, "seed": 3},
    "materials": {"white": {"type": "diffuse", "reflectance": 1.0, "two_sided": true}},
    "shapes": [{"type": "obj", "file": ")" + test::source_dir() + R"(/scenes/meshes/bunny.obj", "material": "white", "smooth": false}],
    "environment": {"type": "constant", "radiance": 0.8}
  })");
  Scene s = load_scene(scene);
  RenderResult r = render::render(s, test::quiet());
  // The object covers a good part of the frame (so the test exercises it).
  double covered = 0;
  for (float m : r.mask.pixels) covered += m;
  CHECK(covered / r.mask.pixel_count() > 0.2);
  check_against_constant(r, constant_spectrum_rgb(0.8f));
}

TEST_CASE("white furnace under a D65 environment renders sRGB white") {
  // Same furnace lit by a D65 environment of luminance 1 → sRGB (1, 1, 1) (within the 2e-3
  // of D65 vs the sRGB white point, inside the noise).
  std::string dir = test::scratch_dir("furnace_d65");
  std::string scene = test::write_scene(dir, "furnace.json", R"({
    "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40},
    "film": {"width": 24, "height": 24},
    "integrator": {"spp": 256, "max_depth": 16, "seed": 5},
    "materials": {"white": {"type": "diffuse", "reflectance": 1.0}},
    "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "white"}],
    "environment": {"type": "constant", "radiance": "d65"}
  })");
  RenderResult r = render::render(load_scene(scene), test::quiet());
  auto xyz = spectrum_to_xyz([d = Spectrum::d65(1.f)](float l) { return d(l); });
  check_against_constant(r, xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2])));
}

TEST_CASE("pbrt-v4 closed form: inside a sphere with Kd = 0.5 and Le = 0.5 the radiance is 1") {
  std::string dir = test::scratch_dir("closed_form");
  std::string scene = test::write_scene(dir, "inside.json", R"({
    "camera": {"position": [0.1, -0.2, 0.3], "look_at": [1, 0.3, -0.5], "fov": 60},
    "film": {"width": 24, "height": 24},
    "integrator": {"spp": 256, "max_depth": 100, "rr_depth": 3, "seed": 11},
    "materials": {"half": {"type": "diffuse", "reflectance": 0.5}},
    "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "half",
                "flip_normals": true, "emission": 0.5}]
  })");
  Scene s = load_scene(scene);
  RenderResult r = render::render(s, test::quiet());
  // Paths are cut after 100 bounces: a bias of 0.5^100, far below the noise.
  check_against_constant(r, constant_spectrum_rgb(1.0f));
}

TEST_CASE("a closed-form render with the wrong answer is rejected (the test has power)") {
  // Same sphere with Kd = 0.45: radiance 0.5 / 0.55 ≈ 0.909, which the Z-test against 1 must
  // reject.
  std::string dir = test::scratch_dir("closed_form_power");
  std::string scene = test::write_scene(dir, "inside.json", R"({
    "camera": {"position": [0, 0, 0], "look_at": [1, 0, 0], "fov": 60},
    "film": {"width": 16, "height": 16},
    "integrator": {"spp": 64, "max_depth": 100, "seed": 2},
    "materials": {"m": {"type": "diffuse", "reflectance": 0.45}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m", "flip_normals": true, "emission": 0.5}]
  })");
  RenderResult r = render::render(load_scene(scene), test::quiet());
  auto z = test::z_test_pooled(r.image, r.variance, r.spp, constant_spectrum_rgb(1.f), 1e-3);
  CHECK_FALSE(z.passed());
}

TEST_CASE("a white plane under the studio map renders its irradiance / π (texel quadrature)") {
  // A one-sided white Lambertian plane facing up, alone under the studio map, seen from above:
  // every pixel shows L = (1/π) ∫_{upper hemisphere} L_env(ω) cos θ dω — one bounce, nothing to
  // occlude. Exercises the map's NEE (alias-table texel choice, directions in the texel's solid
  // angle), the BSDF-sampled escapes' map lookup, and the MIS weights between them. The map is
  // piecewise constant and gray (value v × D65 of luminance 1), so the integral is a sum over
  // the texels of v · Δφ · (sin²θ₁ − sin²θ₀)/2 for the rows above the horizon (θ ≤ π/2: rows
  // 0..63 of 128); a rotation about y does not change it.
  std::string dir = test::scratch_dir("studio_plane");
  std::string scene = test::write_scene(dir, "plane.json", R"({
    "camera": {"position": [0, 1, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 10},
    "film": {"width": 16, "height": 16},
    "integrator": {"spp": 256, "max_depth": 4, "seed": 9},
    "materials": {"white": {"type": "diffuse", "reflectance": 1.0}},
    "shapes": [{"type": "rectangle", "center": [0, 0, 0], "u": [50, 0, 0], "v": [0, 0, -50], "material": "white"}],
    "environment": {"type": "studio", "scale": 1.0, "rotate": 30}
  })");
  RenderResult r = render::render(load_scene(scene), test::quiet());
  Image map = make_studio_map();
  double irradiance = 0;
  for (int y = 0; y < map.height / 2; ++y) {
    double t0 = kPiD * y / map.height, t1 = kPiD * (y + 1) / map.height;
    double weight = 2 * kPiD / map.width * 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
    for (int x = 0; x < map.width; ++x) irradiance += map.at(x, y)[0] * weight;
  }
  auto xyz = spectrum_to_xyz([d = Spectrum::d65(1.f)](float l) { return d(l); });
  Rgb white = xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  Rgb expected{};
  for (int k = 0; k < 3; ++k) expected[k] = float(irradiance / kPiD) * white[k];
  check_against_constant(r, expected);
}
