// Renderer throughput (issue 4's benchmark): the path tracer's rays per second on a diffuse
// scene next to the raw Embree throughput of incoherent rays on the same BVH (origins on the
// surfaces, uniformly random directions), measured in the same run and bracketing the render
// (raw, render, raw) so that load on the machine affects both alike; then samples per second
// with the first shape's material replaced by each material given on the command line.
//
// Run from the repository root:
//   build/bin/bench_render [--scene scenes/default.json] [--spp 32] [--threads 0] [--rays 2000000]
//                [--measured FILE.bsdf|.binary]... [--analytic "TYPE key=value ..."]...
//                [--fbrdf FILE.fbrdf]...
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "renderer/film/camera.h"
#include "renderer/integrator/rng.h"
#include "renderer/lights/distribution.h"
#include "renderer/render.h"

using namespace facet;
using namespace facet::render;

namespace {

struct Ray {
  Vec3 o, d;
};

// Incoherent rays: a point on a random triangle (by area) of any shape, offset off the
// surface, and a uniformly random direction on the side it was offset to.
std::vector<Ray> make_rays(const Scene& scene, size_t n) {
  std::vector<std::pair<int, uint32_t>> tris;
  std::vector<double> areas;
  for (size_t s = 0; s < scene.shapes.size(); ++s)
    for (size_t t = 0; t < scene.shapes[s].mesh.triangle_count(); ++t) {
      tris.push_back({int(s), uint32_t(t)});
      areas.push_back(scene.shapes[s].mesh.triangle_area(t));
    }
  Distribution1D dist(areas);
  std::vector<Ray> rays(n);
  Pcg32 rng(12345, 1);
  for (auto& r : rays) {
    auto [s, t] = tris[dist.sample_discrete(rng.uniform())];
    const TriangleMesh& m = scene.shapes[s].mesh;
    float su = std::sqrt(rng.uniform()), r2 = rng.uniform();
    SurfacePoint sp = surface_point(m, t, r2 * su, su * (1 - r2), {});  // uniform in the triangle
    Vec3 d = sample_uniform_sphere(rng.uniform2());
    Vec3 n = dot(d, sp.ng) >= 0 ? sp.ng : -sp.ng;
    r.o = sp.p + n * (1e-4f * (1 + std::max({std::abs(sp.p.x), std::abs(sp.p.y), std::abs(sp.p.z)})));
    r.d = d;
  }
  return rays;
}

// Camera rays through every pixel (jittered), repeated to n: the renderer's primary rays.
std::vector<Ray> make_camera_rays(const Scene& scene, size_t n) {
  PinholeCamera cam(scene.camera, scene.film.width, scene.film.height);
  std::vector<Ray> rays(n);
  Pcg32 rng(777, 3);
  for (size_t i = 0; i < n; ++i) {
    size_t p = i % (size_t(scene.film.width) * scene.film.height);
    float x = float(p % scene.film.width) + rng.uniform(), y = float(p / scene.film.width) + rng.uniform();
    rays[i] = {cam.origin(), cam.direction(x, y)};
  }
  return rays;
}

double raw_rays_per_second(const Scene& scene, const std::vector<Ray>& rays, int threads, double* hit_fraction) {
  std::atomic<uint64_t> hits{0};
  auto start = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      uint64_t h = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) h += scene.embree->intersect(rays[i].o, rays[i].d).hit;
      hits += h;
    });
  });
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (hit_fraction) *hit_fraction = double(hits) / rays.size();
  return rays.size() / s;
}

struct Variant {
  std::string label;
  BrdfPtr brdf;
};

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path = "scenes/default.json";  // run from the repository root
  int spp = 32, threads = 0;
  size_t nrays = 2'000'000;
  std::vector<std::pair<std::string, std::string>> materials;  // (kind, argument)
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_render: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scene") scene_path = next();
    else if (a == "--spp") spp = std::stoi(next());
    else if (a == "--threads") threads = std::stoi(next());
    else if (a == "--rays") nrays = size_t(std::stoll(next()));
    else if (a == "--measured" || a == "--analytic" || a == "--fbrdf") materials.push_back({a.substr(2), next()});
    else {
      std::fprintf(stderr, "usage: bench_render [--scene S] [--spp N] [--threads N] [--rays N] "
                           "[--measured F] [--analytic \"TYPE k=v ...\"] [--fbrdf F]\n");
      return 2;
    }
  }
  try {
    if (threads <= 0) threads = tbb::this_task_arena::max_concurrency();
    SceneOptions so;
    so.spp = spp;
    so.threads = threads;
    Scene scene = load_scene(scene_path, so);
    std::printf("scene %s: %zu triangles, %dx%d, %d spp, %d threads\n", scene.path.c_str(), scene.triangle_count(),
                scene.film.width, scene.film.height, spp, threads);
    auto rays = make_rays(scene, nrays);
    RenderOptions ro;
    ro.progress = false;
    raw_rays_per_second(scene, rays, threads, nullptr);  // warm-up
    double hit = 0;
    double raw1 = raw_rays_per_second(scene, rays, threads, &hit);
    RenderResult r = render::render(scene, ro);
    double raw2 = raw_rays_per_second(scene, rays, threads, nullptr);
    double raw = 0.5 * (raw1 + raw2);
    std::printf("raw Embree rtcIntersect1, incoherent: %.2f M rays/s (%.2f and %.2f; %.0f%% hit)\n", raw * 1e-6,
                raw1 * 1e-6, raw2 * 1e-6, 100 * hit);
    double cam_hit = 0;
    double cam = raw_rays_per_second(scene, make_camera_rays(scene, nrays), threads, &cam_hit);
    std::printf("raw Embree rtcIntersect1, camera rays: %.2f M rays/s (%.0f%% hit)\n", cam * 1e-6, 100 * cam_hit);
    std::printf("renderer (diffuse scene):            %.2f M rays/s = %.0f%% of raw; %.3f M samples/s; %.2f rays/sample; %.2f s\n",
                r.rays_per_second * 1e-6, 100 * r.rays_per_second / raw, r.samples_per_second * 1e-6,
                double(r.rays) / r.samples, r.seconds);

    std::vector<Variant> variants;
    LoadOptions lo;
    lo.lambda_min = scene.film.lambda_min;
    lo.lambda_max = scene.film.lambda_max;
    for (const auto& [kind, arg] : materials) {
      if (kind == "measured") {
        variants.push_back({"measured " + arg, load_measured(arg, lo)});
      } else if (kind == "fbrdf") {
        variants.push_back({"factored " + arg, compress::load_fbrdf(arg)});
      } else {
        std::istringstream is(arg);
        std::string type, kv;
        is >> type;
        std::vector<std::string> kvs;
        while (is >> kv) kvs.push_back(kv);
        variants.push_back({"analytic " + arg, make_model(type, ModelParams::parse(kvs, "--analytic"))});
      }
    }
    if (!variants.empty()) {
      int mat = scene.shapes[0].material;
      if (mat < 0) fail("the scene's first shape has no material to replace");
      BrdfPtr original = scene.materials[mat].brdf;
      std::printf("samples per second with shapes[0]'s material replaced:\n");
      std::printf("  %-48s %.3f M samples/s (%.2f M rays/s)\n", ("diffuse (" + scene.materials[mat].name + ")").c_str(),
                  r.samples_per_second * 1e-6, r.rays_per_second * 1e-6);
      for (const auto& v : variants) {
        scene.materials[mat].brdf = v.brdf;
        RenderResult rv = render::render(scene, ro);
        std::printf("  %-48s %.3f M samples/s (%.2f M rays/s, %llu NaN)\n", v.label.c_str(), rv.samples_per_second * 1e-6,
                    rv.rays_per_second * 1e-6, (unsigned long long)rv.nan_samples);
      }
      scene.materials[mat].brdf = original;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_render: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
