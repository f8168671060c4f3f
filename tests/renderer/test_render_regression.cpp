// Rendering as a whole: the same seed gives the same image bit for bit with 1 and 2 threads;
// a low-spp render agrees with a high-spp render of the same scene (per-pixel Z-test with both
// images' sample variances, Šidák-corrected, after Mitsuba 3's test_renders.py) and a render
// of a slightly different scene is rejected by the same test; NaN samples are counted and
// dropped; the auxiliary images are what they claim.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

#include "brdf/util/error.h"
#include "brdf/sampling.h"
#include "render_test_util.h"
#include "support/test_paths.h"
#include "renderer/film/camera.h"
#include "renderer/integrator/path_tracer.h"

using namespace facet;
using namespace facet::render;

namespace {

std::string bunny_scene(const std::string& dir, const std::string& name, float albedo_r, int w) {
  return test::write_scene(dir, name, R"({
    "camera": {"position": [0, 0.85, 3.2], "look_at": [0, 0.42, 0], "fov": 24},
    "film": {"width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(w) + R"(},
    "integrator": {"spp": 16, "max_depth": 6, "seed": 1},
    "materials": {"o": {"type": "diffuse", "reflectance": [)" + std::to_string(albedo_r) + R"(, 0.35, 0.1]},
                  "g": {"type": "diffuse", "reflectance": 0.4}},
    "shapes": [{"type": "obj", "file": ")" + test::source_dir() + R"(/scenes/meshes/bunny.obj", "material": "o"},
               {"type": "rectangle", "u": [4, 0, 0], "v": [0, 0, -4], "material": "g"},
               {"type": "disk", "center": [1.5, 2.5, 1.5], "normal": [-1, -1.5, -1], "radius": 0.4, "emission": {"type": "blackbody", "temperature": 4000, "scale": 6}}],
    "environment": {"type": "studio"}
  })");
}

}  // namespace

TEST_CASE("same seed, 1 or 2 threads: identical images") {
  std::string dir = test::scratch_dir("determinism");
  Scene s = load_scene(bunny_scene(dir, "s.json", 0.8f, 40), test::overrides(8));
  RenderResult a = render::render(s, test::quiet(1));
  RenderResult b = render::render(s, test::quiet(2, 7));
  REQUIRE(a.image.pixels.size() == b.image.pixels.size());
  CHECK(std::memcmp(a.image.pixels.data(), b.image.pixels.data(), a.image.pixels.size() * sizeof(float)) == 0);
  CHECK(std::memcmp(a.variance.pixels.data(), b.variance.pixels.data(), a.variance.pixels.size() * sizeof(float)) == 0);
  CHECK(a.rays == b.rays);
  // A different seed gives a different image.
  Scene s2 = load_scene(bunny_scene(dir, "s.json", 0.8f, 40), test::overrides(8, 99));
  RenderResult c = render::render(s2, test::quiet(2));
  CHECK(std::memcmp(a.image.pixels.data(), c.image.pixels.data(), a.image.pixels.size() * sizeof(float)) != 0);
}

TEST_CASE("a low-spp render matches a high-spp render of the same scene (Z-test)") {
  std::string dir = test::scratch_dir("regression");
  const int w = 40;
  Scene lo_scene = load_scene(bunny_scene(dir, "a.json", 0.8f, w), test::overrides(32, 7));
  Scene hi_scene = load_scene(bunny_scene(dir, "a.json", 0.8f, w), test::overrides(256, 8));
  RenderResult lo = render::render(lo_scene, test::quiet());
  RenderResult hi = render::render(hi_scene, test::quiet());
  // Both are unbiased estimates of the same image with independent seeds and the same
  // per-sample estimator, so one per-sample variance σ² per pixel channel serves both, taken
  // from the 256-spp render (a pixel's own estimate at 32 spp is unreliable where the
  // estimator is skewed). The test compares means over 4×4-pixel blocks: Z = (ā − b̄) /
  // sqrt(Σσ²/16² · (1/32 + 1/256)) is ~N(0, 1) by the CLT (512 samples per block in the
  // low-spp image). With m = 10·10·3 block tests at an overall level of 1e-3 (Šidák) the
  // threshold is |Z| ≈ 4.5.
  auto z = test::z_test_blocks(lo.image, lo.spp, hi.image, hi.spp, hi.variance, 4, 1e-3);
  INFO("max |Z| " << z.max_abs_z << " at pixel " << z.worst_pixel << " (threshold " << z.threshold << ")");
  CHECK(z.passed());

  // The same test rejects a scene whose bunny reflects 25% less red (0.6 instead of 0.8).
  Scene other = load_scene(bunny_scene(dir, "b.json", 0.6f, w), test::overrides(32, 7));
  RenderResult diff = render::render(other, test::quiet());
  auto z2 = test::z_test_blocks(diff.image, diff.spp, hi.image, hi.spp, hi.variance, 4, 1e-3);
  INFO("changed scene: max |Z| " << z2.max_abs_z);
  CHECK_FALSE(z2.passed());
}

TEST_CASE("auxiliary images: object mask and first-hit cosines") {
  std::string dir = test::scratch_dir("aux");
  // A sphere of radius 1 seen from far away along −z on a black background.
  std::string path = test::write_scene(dir, "s.json", R"({
    "camera": {"position": [0, 0, 20], "look_at": [0, 0, 0], "fov": 8},
    "film": {"width": 33, "height": 33},
    "integrator": {"spp": 4, "max_depth": 1},
    "materials": {"m": {"type": "diffuse"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m"}],
    "environment": {"type": "constant", "radiance": 1}
  })");
  RenderResult r = render::render(load_scene(path), test::quiet());
  CHECK(r.mask.at(16, 16)[0] == 1.f);
  CHECK(r.mask.at(0, 0)[0] == 0.f);
  CHECK(r.image.at(0, 0)[1] > 0.5f);      // background shows the environment
  CHECK(r.cos_view.at(16, 16)[0] > 0.99f);  // the centre faces the camera
  // Near the silhouette the view is grazing.
  float edge_cos = 1;
  for (int x = 0; x < 16; ++x)
    if (r.mask.at(x, 16)[0] == 1.f) {
      edge_cos = r.cos_view.at(x, 16)[0];
      break;
    }
  CHECK(edge_cos < 0.5f);
  // The light cosine is a mean of NEE-direction cosines: in (0, 1] on the object, 0 off it.
  CHECK(r.cos_light.at(16, 16)[0] > 0.f);
  CHECK(r.cos_light.at(16, 16)[0] <= 1.f);
  CHECK(r.cos_light.at(0, 0)[0] == 0.f);
}

namespace {
// A material that returns NaN for half of the directions: the renderer must count those
// samples, drop them, and keep the image finite.
class NanBrdf final : public Brdf {
 public:
  std::string describe() const override { return "NaN test material"; }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> out) const override {
    for (size_t k = 0; k < lambda.size(); ++k) out[k] = wo.x > 0 ? std::nanf("") : 0.3f;
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override {
    Vec3 wo = sample_cosine_hemisphere(u);
    return {wo, wo.z * kInvPi};
  }
  float pdf(const Vec3&, const Vec3& wo) const override { return wo.z > 0 ? wo.z * kInvPi : 0.f; }
};
}  // namespace

TEST_CASE("NaN samples are counted and dropped, the image stays finite") {
  std::string dir = test::scratch_dir("nan");
  std::string path = test::write_scene(dir, "s.json", R"({
    "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 30},
    "film": {"width": 16, "height": 16},
    "integrator": {"spp": 8},
    "materials": {"m": {"type": "diffuse"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m"}],
    "environment": {"type": "constant", "radiance": 1}
  })");
  Scene s = load_scene(path);
  s.materials[0].brdf = std::make_shared<NanBrdf>();
  RenderResult r = render::render(s, test::quiet());
  CHECK(r.nan_samples > 0);
  CHECK(r.nan_samples < r.samples);
  for (float v : r.image.pixels) CHECK(std::isfinite(v));
  write_render_outputs(r, s, dir + "/out/nan");
  ImageMetadata meta;
  Image back = read_image(dir + "/out/nan.exr", &meta);
  CHECK(meta["facet:nan_samples"] == std::to_string(r.nan_samples));
  CHECK(meta["facet:spp"] == "8");
  CHECK(meta["facet:scene"] == s.path);
}

TEST_CASE("the bundled default scene: 16 spp against 512 spp (block Z-test)", "[slow]") {
  // As the regression test above, on scenes/default.json at 96×96 (studio lighting only).
  SceneOptions lo_opt = test::overrides(16, 21, 96), hi_opt = test::overrides(512, 22, 96);
  Scene lo_s = load_scene(test::source_dir() + "/scenes/default.json", lo_opt);
  Scene hi_s = load_scene(test::source_dir() + "/scenes/default.json", hi_opt);
  RenderResult lo = render::render(lo_s, test::quiet()), hi = render::render(hi_s, test::quiet());
  auto z = test::z_test_blocks(lo.image, lo.spp, hi.image, hi.spp, hi.variance, 4, 1e-3);
  INFO("max |Z| " << z.max_abs_z << " (threshold " << z.threshold << ")");
  CHECK(z.passed());
  CHECK(lo.nan_samples + hi.nan_samples == 0);
}

// bench_render replays the log as the renderer's own rays: it must hold every ray the path
// tracer counts, in order, starting with the camera ray, and stop when detached.
TEST_CASE("the path tracer's ray log holds every ray it traces") {
  std::string dir = test::scratch_dir("ray_log");
  Scene s = load_scene(bunny_scene(dir, "s.json", 0.8f, 16), test::overrides(1));
  PathTracer tracer(s);
  PinholeCamera camera(s.camera, s.film.width, s.film.height);
  WavelengthSampler wavelengths(s.film.lambda_min, s.film.lambda_max);
  std::vector<TracedRay> log;
  tracer.set_ray_log(&log);
  uint64_t rays = 0;
  size_t shadow = 0, bounce = 0;
  for (int p = 0; p < 256; ++p) {
    Pcg32 rng = Pcg32::for_sample(1, uint64_t(p), 0);
    SampledSpectrum lambda, pdf;
    wavelengths.sample(rng.uniform(), lambda, pdf);
    size_t first = log.size();
    Vec3 d = camera.direction(float(p % 16) + 0.5f, float(p / 16) + 0.5f);
    PathSample ps = tracer.trace(camera.origin(), d, lambda, rng);
    rays += ps.rays;
    REQUIRE(log.size() == first + ps.rays);
    CHECK(!log[first].shadow);
    CHECK(log[first].o.x == camera.origin().x);
    CHECK(log[first].d.z == d.z);
    for (size_t i = first + 1; i < log.size(); ++i) {
      (log[i].shadow ? shadow : bounce) += 1;
      CHECK((log[i].shadow ? log[i].tfar > 0 : std::isinf(log[i].tfar)));
    }
  }
  CHECK(log.size() == rays);
  CHECK(shadow > 0);  // the bunny and ground see the studio and the disk light: NEE happens
  CHECK(bounce > 0);
  tracer.set_ray_log(nullptr);
  Pcg32 rng(3, 4);
  SampledSpectrum lambda, pdf;
  wavelengths.sample(0.5f, lambda, pdf);
  tracer.trace(camera.origin(), camera.direction(8, 8), lambda, rng);
  CHECK(log.size() == rays);
}
