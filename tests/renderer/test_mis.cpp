// Multiple importance sampling over every light type the renderer has: area lights on each
// shape kind (disk, sphere, rectangle — two-sided and tilted —, an OBJ mesh), the constant,
// studio and lat-long environments, and an area light together with an environment (the
// light-selection probability enters both strategies' densities). For each, the radiance the
// path tracer returns along fixed rays, at four fixed wavelengths, is estimated three ways:
// next-event estimation alone, BRDF-sampled hits of the lights alone (both weight 1, each
// unbiased on its own) and the two combined by MIS (power heuristic). All three estimate the
// same integral, so they agree if and only if — up to noise — the MIS weights of the two
// strategies sum to one wherever either can produce a light path (a weight missing the light
// selection probability, a solid-angle density in the wrong measure, or a light that one
// strategy cannot reach makes them differ). Paths run to depth 3 with Russian roulette, over a
// diffuse ground and a rough gold sphere (occlusion, a glossy lobe, interreflection).
//
// Tolerance: each estimate is the mean of n = 16384 independent paths (independent seeds per
// strategy), so the difference of two has variance σa²/n + σb²/n with σ² each strategy's own
// sample variance; by the CLT Z = Δ / sqrt(σa²/n + σb²/n) is ~N(0, 1). The lights are large
// and near (a disk of radius 0.5 at height 1.2, spheres of radius 0.35, environments), so that
// BRDF sampling — the noisier strategy, whose estimator is a rare large value when a light is
// small — hits them often enough for the normal approximation and the sample variance to hold:
// the largest |Z| over the 128 comparisons of a scene reads 1.3–2.6, as the
// maximum of 128 standard normals should (about 2.7). Per scene the 2 × 16 × 4 comparisons
// share an overall false-alarm level of 1e-3 (Šidák), i.e. |Z| ≲ 4.5. The test's power: the
// same comparison rejects NEE with a light 10 % brighter, and a light-selection probability
// left out of the MIS weight of a BRDF-sampled hit of an area light (tried by hand: |Z| 17 in
// the scene with three lights).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "render_test_util.h"
#include "renderer/image/image.h"
#include "renderer/integrator/path_tracer.h"
#include "renderer/scene/scene.h"

using namespace facet;
using namespace facet::render;

namespace {

constexpr int kPaths = 16384;
const SampledSpectrum kLambda{430.f, 510.f, 590.f, 670.f};

struct Ray {
  Vec3 o, d;
};

/// Rays from a viewpoint above the scene to a 4 × 3 grid of points on the ground and to four
/// points of the rough gold sphere (where BRDF sampling is the better strategy).
std::vector<Ray> query_rays() {
  std::vector<Ray> rays;
  const Vec3 eye{0.f, 1.6f, 3.f};
  for (float z : {-0.8f, 0.f, 0.8f})
    for (float x : {-1.2f, -0.4f, 0.4f, 1.2f}) rays.push_back({eye, normalize(Vec3{x, 0.f, z} - eye)});
  for (Vec3 p : {Vec3{0.5f, 0.45f, 0.35f}, Vec3{0.3f, 0.35f, 0.3f}, Vec3{0.7f, 0.35f, 0.3f}, Vec3{0.5f, 0.2f, 0.4f}})
    rays.push_back({eye, normalize(p - eye)});
  return rays;
}

/// Mean and per-sample variance of the radiance along each ray, at each wavelength.
struct Estimate {
  std::vector<double> mean, var;  // [ray × kWavelengths + k]
};

Estimate estimate(const Scene& scene, LightEstimators strategy, uint64_t seed) {
  const std::vector<Ray> rays = query_rays();
  PathTracer tracer(scene, strategy);
  Estimate e;
  e.mean.assign(rays.size() * kWavelengths, 0.0);
  e.var.assign(rays.size() * kWavelengths, 0.0);
  for (size_t i = 0; i < rays.size(); ++i) {
    double sum[kWavelengths] = {}, sum2[kWavelengths] = {};
    for (int s = 0; s < kPaths; ++s) {
      Pcg32 rng = Pcg32::for_sample(seed, i, uint64_t(s));
      SampledSpectrum l = tracer.trace(rays[i].o, rays[i].d, kLambda, rng).radiance;
      for (int k = 0; k < kWavelengths; ++k) {
        sum[k] += l[k];
        sum2[k] += double(l[k]) * l[k];
      }
    }
    for (int k = 0; k < kWavelengths; ++k) {
      const double m = sum[k] / kPaths;
      e.mean[i * kWavelengths + k] = m;
      e.var[i * kWavelengths + k] = std::max(0.0, (sum2[k] - kPaths * m * m) / (kPaths - 1));
    }
  }
  return e;
}

/// The largest |Z| of a against b over every ray and wavelength, with where it is.
struct Worst {
  double z = 0;
  size_t at = 0;
};
Worst max_abs_z(const Estimate& a, const Estimate& b) {
  Worst w;
  for (size_t j = 0; j < a.mean.size(); ++j) {
    const double se = std::sqrt((a.var[j] + b.var[j]) / kPaths);
    const double z = se > 0 ? std::abs(a.mean[j] - b.mean[j]) / se : (a.mean[j] == b.mean[j] ? 0.0 : HUGE_VAL);
    if (z > w.z) w = {z, j};
  }
  return w;
}

/// The scene: a diffuse ground, a rough gold sphere, and the lights given (JSON shape entries
/// and an environment, either may be empty).
std::string scene_json(const std::string& lights, const std::string& environment) {
  return R"({
  "camera": {"position": [0, 1.6, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 4, "height": 4, "lambda_min": 400, "lambda_max": 700},
  "integrator": {"spp": 1, "max_depth": 3, "rr_depth": 2, "seed": 1},
  "materials": {"ground": {"type": "diffuse", "reflectance": [0.7, 0.5, 0.3]},
                "gold": {"type": "ggx_conductor", "metal": "gold", "alpha": 0.3}},
  "shapes": [{"type": "rectangle", "u": [2, 0, 0], "v": [0, 0, -2], "material": "ground"},
             {"type": "sphere", "center": [0.5, 0.3, 0.1], "radius": 0.3, "material": "gold"})" +
         (lights.empty() ? "" : ",\n             " + lights) + "]" +
         (environment.empty() ? "" : ",\n  \"environment\": " + environment) + "\n}";
}

/// An octahedron of radius 1 about the origin, faces wound counter-clockwise seen from outside
/// (so its normals face out: a one-sided emitter lights the scene).
std::string write_octahedron(const std::string& dir) {
  std::string path = dir + "/octahedron.obj";
  std::ofstream(path) << "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
                         "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
  return path;
}

/// A 64 × 32 lat-long map: a sky gradient with a broad warm blob (sampled by luminance).
std::string write_latlong(const std::string& dir) {
  Image img(64, 32, 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double theta = (y + 0.5) / img.height * kPiD, phi = (x + 0.5) / img.width * 2 * kPiD;
      const double blob = 6.0 * std::exp(-(std::pow(theta - 0.7, 2) + std::pow(phi - 2.0, 2)) / 0.15);
      float* p = img.at(x, y);
      p[0] = float(0.3 + 0.4 * std::cos(theta / 2) + blob);
      p[1] = float(0.35 + 0.5 * std::cos(theta / 2) + 0.7 * blob);
      p[2] = float(0.5 + 0.6 * std::cos(theta / 2) + 0.3 * blob);
    }
  std::string path = dir + "/sky.exr";
  write_exr(path, img);
  return path;
}

struct LightCase {
  std::string name, lights, environment;
};

}  // namespace

TEST_CASE("MIS: NEE alone, BRDF sampling alone and MIS agree for every light type") {
  const std::string dir = test::scratch_dir("mis");
  const std::string disk =
      R"({"type": "disk", "center": [0, 1.2, 0], "normal": [0, -1, 0], "radius": 0.5, "emission": {"type": "constant", "value": 3}})";
  const std::vector<LightCase> cases = {
      {"disk", disk, ""},
      {"sphere emitter with a material",
       R"({"type": "sphere", "center": [-0.6, 0.9, -0.3], "radius": 0.35, "material": "ground", "emission": {"type": "blackbody", "temperature": 4000, "scale": 4}})",
       ""},
      {"tilted two-sided rectangle",
       R"({"type": "rectangle", "center": [0, 1.0, -0.2], "u": [0.5, 0, 0], "v": [0, 0.3, 0.4], "two_sided_emission": true, "emission": {"type": "constant", "value": 3}})",
       ""},
      {"OBJ mesh (one-sided octahedron)",
       R"({"type": "obj", "file": ")" + write_octahedron(dir) +
           R"(", "transform": {"scale": 0.4, "translate": [-0.3, 0.9, -0.4]}, "emission": {"type": "d65", "scale": 3}})",
       ""},
      {"constant environment", "", R"({"type": "constant", "radiance": 1})"},
      {"studio environment", "", R"({"type": "studio"})"},
      {"lat-long environment", "", R"({"type": "latlong", "file": ")" + write_latlong(dir) + R"("})"},
      {"disk, sphere emitter and constant environment",
       disk + R"(, {"type": "sphere", "center": [-0.6, 0.9, -0.3], "radius": 0.35, "emission": {"type": "constant", "value": 2}})",
       R"({"type": "constant", "radiance": 0.5})"},
  };
  const double threshold = test::normal_two_sided_quantile(test::sidak(1e-3, 2.0 * query_rays().size() * kWavelengths));
  for (const LightCase& c : cases) {
    SECTION(c.name) {
      Scene scene = load_scene(test::write_scene(dir, "scene.json", scene_json(c.lights, c.environment)), test::overrides(1));
      REQUIRE(scene.area_lights.size() + (scene.environment ? 1 : 0) >= 1);
      const Estimate mis = estimate(scene, LightEstimators::mis, 11);
      const Estimate nee = estimate(scene, LightEstimators::light_only, 12);
      const Estimate brdf = estimate(scene, LightEstimators::brdf_only, 13);
      // Something is lit at every query point (else agreement would be vacuous there).
      for (size_t i = 0; i < query_rays().size(); ++i) {
        INFO("ray " << i);
        CHECK(mis.mean[i * kWavelengths + 1] > 0);
      }
      const Worst zn = max_abs_z(mis, nee), zb = max_abs_z(mis, brdf);
      INFO("MIS vs NEE only: max |Z| " << zn.z << " at ray " << zn.at / kWavelengths << ", lambda "
                                       << kLambda[zn.at % kWavelengths] << " (" << mis.mean[zn.at] << " vs "
                                       << nee.mean[zn.at] << "); MIS vs BRDF only: max |Z| " << zb.z << " at ray "
                                       << zb.at / kWavelengths << " (" << mis.mean[zb.at] << " vs "
                                       << brdf.mean[zb.at] << "); threshold " << threshold);
      CHECK(zn.z <= threshold);
      CHECK(zb.z <= threshold);
    }
  }
}

TEST_CASE("MIS check's power: NEE with a light 10 % brighter is rejected") {
  const std::string dir = test::scratch_dir("mis_power");
  auto disk = [](double value) {
    return R"({"type": "disk", "center": [0, 1.2, 0], "normal": [0, -1, 0], "radius": 0.5, "emission": {"type": "constant", "value": )" +
           std::to_string(value) + "}}";
  };
  Scene scene = load_scene(test::write_scene(dir, "a.json", scene_json(disk(3.0), "")), test::overrides(1));
  Scene brighter = load_scene(test::write_scene(dir, "b.json", scene_json(disk(3.3), "")), test::overrides(1));
  const double threshold = test::normal_two_sided_quantile(test::sidak(1e-3, 2.0 * query_rays().size() * kWavelengths));
  const Worst z = max_abs_z(estimate(scene, LightEstimators::mis, 11), estimate(brighter, LightEstimators::light_only, 12));
  INFO("max |Z| " << z.z << ", threshold " << threshold);
  CHECK(z.z > threshold);
}
