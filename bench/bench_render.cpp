// Renderer throughput per material (issues 4 and 12): samples and rays per second of the path
// tracer on a scene with each material, next to the raw Embree throughput of the same
// material's rays, and the process's peak memory with that material, in one run:
//   - "replay": a recording of the renderer's own rays (camera, bounce and shadow rays, traced
//     by the same path tracer over the whole image at a few samples per pixel, in the
//     renderer's tile/pixel/sample order), replayed through bare rtcIntersect1/rtcOccluded1
//     calls — the like-for-like figure that the targets refer to (issue 12: >= 70 %). It is
//     recorded again for each material: the rays depend on what the material scatters;
//   - "random": origins on the surfaces, uniformly random directions (rtcIntersect1) — in an
//     open scene most of them leave without a hit and cost Embree little;
//   - camera rays alone (coherent primary rays);
//   - the BRDF calls of the recorded paths (eval, eval_pdf, sample_eval with their arguments),
//     replayed through the materials alone: the per-sample split of the time into Embree, the
//     materials and the rest, and the ceiling that the materials' own cost puts on the % of raw.
// The raw figures bracket each render (raw, render, raw) so that load on the machine affects
// both alike, in --repeat rounds of which the median (by ratio) is reported.
//
// Materials: the scene's own (as the scene file names them), then shapes[0]'s material replaced
// by each material given on the command line, in that order; each replaced one is released
// before the next is loaded. Peak memory is the process's peak resident set (VmHWM) from the
// material's loading to the end of a first render with it, before the benchmark's own ray
// buffers exist (the peak is reset before each material: /proc/self/clear_refs "5"): the
// scene, Embree's BVH, the material (for the scene's own, the whole scene's loading), the
// render's buffers and the code.
//
// Default: the main job's scene, scenes/morpho.json, with its measured Morpho material
// (out/morpho.bsdf) and with its compressed fit (out/morpho.fbrdf); make them with
//   build/bin/facet measure --model morpho --preset database -o out/morpho.bsdf   (~1 min)
//   build/bin/facet fit out/morpho.bsdf -o out/morpho.fbrdf                       (~1-2 min)
// Other scenes: scenes/default.json (3,676 triangles, diffuse) and scenes/dense.json (the bunny
// Loop-subdivided to 940,544 triangles, the size class of the paper's Buddha).
//
// pbrt-v4's figures, for the samples/s target (issue 12: facet >= 3x pbrt-v4; measured there,
// not by this benchmark, whose machines have no pbrt-v4): unit sphere on a diffuse disk under a
// uniform D65 environment, 256², 64 spp, CPU, 2 threads, the same .bsdf files: pbrt-v4
// 0.29–0.31 M samples/s with the anisotropic Morpho file, where facet then rendered 0.63–0.77 M
// samples/s. bench/scenes/pbrt_sphere.json is that scene as described (its camera is ours):
//   build/bin/bench_render --scene bench/scenes/pbrt_sphere.json --fbrdf out/morpho.fbrdf --spp 64
// Compare facet's figures there before and after a change, on one machine, rather than with
// pbrt-v4's recorded ones: the framing and the machine both move samples/s. On one machine
// (2026-12-17, 2 threads, alternating runs), the code the issue measured (f653f59) renders this
// scene with the measured file at 1.50–1.70 M samples/s (median 1.62) and a0d509f at 1.64–1.83
// (median 1.77): 1.09x, so about 2.2–2.9x pbrt-v4's recorded figure (1.09 x 0.63–0.77 / 0.29–0.31).
//
// Run from the repository root:
//   build/bin/bench_render [--scene scenes/morpho.json] [--spp 16] [--threads 0] [--rays 2000000] [--repeat 3]
//                [--measured FILE.bsdf|.binary]... [--analytic "TYPE key=value ..."]... [--fbrdf FILE.fbrdf]...
//   (with the default scene and no material given: --fbrdf out/morpho.fbrdf --analytic "lambertian albedo=0.5")
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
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
#include "renderer/film/spectral_film.h"
#include "renderer/integrator/path_tracer.h"
#include "renderer/integrator/rng.h"
#include "renderer/lights/distribution.h"
#include "renderer/render.h"

using namespace facet;
using namespace facet::render;

namespace {

// Incoherent rays: a point on a random triangle (by area) of any shape, offset off the
// surface, and a uniformly random direction on the side it was offset to.
std::vector<TracedRay> make_random_rays(const Scene& scene, size_t n) {
  std::vector<std::pair<int, uint32_t>> tris;
  std::vector<double> areas;
  for (size_t s = 0; s < scene.shapes.size(); ++s)
    for (size_t t = 0; t < scene.shapes[s].mesh.triangle_count(); ++t) {
      tris.push_back({int(s), uint32_t(t)});
      areas.push_back(scene.shapes[s].mesh.triangle_area(t));
    }
  Distribution1D dist(areas);
  std::vector<TracedRay> rays(n);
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
    r.tfar = std::numeric_limits<float>::infinity();
    r.shadow = false;
  }
  return rays;
}

// Camera rays through every pixel (jittered), repeated to n: the renderer's primary rays.
std::vector<TracedRay> make_camera_rays(const Scene& scene, size_t n) {
  PinholeCamera cam(scene.camera, scene.film.width, scene.film.height);
  std::vector<TracedRay> rays(n);
  Pcg32 rng(777, 3);
  for (size_t i = 0; i < n; ++i) {
    size_t p = i % (size_t(scene.film.width) * scene.film.height);
    float x = float(p % scene.film.width) + rng.uniform(), y = float(p / scene.film.width) + rng.uniform();
    rays[i] = {cam.origin(), cam.direction(x, y), std::numeric_limits<float>::infinity(), false};
  }
  return rays;
}

// One BRDF call of the path tracer, as recorded for the BRDF replay.
struct BrdfCall {
  enum Kind : uint8_t { Eval, EvalPdf, SampleEval };
  const Brdf* brdf;
  Kind kind;
  Vec3 wi, wo;  ///< wo: the evaluated direction (Eval, EvalPdf)
  Vec2 u;       ///< the sample's random numbers (SampleEval)
  SampledSpectrum lambda;
};

// A material that forwards every call to the one it wraps and logs the calls the path tracer
// makes per path vertex (eval, eval_pdf, sample_eval), so that they can be replayed through
// the material alone: what the material costs the render, apart from Embree and the tracer.
class RecordingBrdf final : public Brdf {
 public:
  RecordingBrdf(BrdfPtr inner, std::vector<BrdfCall>* log) : inner_(std::move(inner)), log_(log) {}
  std::string describe() const override { return inner_->describe(); }
  std::span<const float> bands() const override { return inner_->bands(); }
  BandKind band_kind() const override { return inner_->band_kind(); }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> out) const override {
    log(BrdfCall::Eval, wi, wo, {}, lambda);
    inner_->eval(wi, wo, lambda, out);
  }
  void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const override {
    inner_->eval_bands(wi, wo, out);
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override { return inner_->sample(wi, u); }
  float pdf(const Vec3& wi, const Vec3& wo) const override { return inner_->pdf(wi, wo); }
  float eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> f) const override {
    log(BrdfCall::EvalPdf, wi, wo, {}, lambda);
    return inner_->eval_pdf(wi, wo, lambda, f);
  }
  BrdfSample sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda, std::span<float> f) const override {
    log(BrdfCall::SampleEval, wi, {}, u, lambda);
    return inner_->sample_eval(wi, u, lambda, f);
  }
  bool has_data(const Vec3& wi, const Vec3& wo) const override { return inner_->has_data(wi, wo); }
  bool two_sided() const override { return inner_->two_sided(); }
  std::optional<float> ndf(const Vec3& h) const override { return inner_->ndf(h); }

 private:
  void log(BrdfCall::Kind kind, const Vec3& wi, const Vec3& wo, Vec2 u, std::span<const float> lambda) const {
    if (!log_ || lambda.size() != size_t(kWavelengths)) return;
    BrdfCall c{inner_.get(), kind, wi, wo, u, {}};
    std::copy(lambda.begin(), lambda.end(), c.lambda.begin());
    log_->push_back(c);
  }
  BrdfPtr inner_;
  std::vector<BrdfCall>* log_;
};

// The renderer's own rays and BRDF calls.
struct Recording {
  std::vector<TracedRay> rays;
  std::vector<BrdfCall> calls;
  uint64_t samples = 0;
};

// The renderer's own rays: the path tracer run with a ray log over the whole image, tile by
// tile, pixel by pixel, `spp` samples each — the order render() traces them in (per thread) —
// with the same per-sample seeding. `spp` is chosen from a pilot so that about n rays result.
// Every material is wrapped in a RecordingBrdf meanwhile, so the same paths log their BRDF
// calls too; the scene's materials are restored before this returns.
Recording record_renderer(Scene& scene, size_t n, int tile_size) {
  const int w = scene.film.width, h = scene.film.height;
  PinholeCamera camera(scene.camera, w, h);
  WavelengthSampler wavelengths(scene.film.lambda_min, scene.film.lambda_max);
  PathTracer tracer(scene);
  auto sample = [&](int x, int y, int s) {
    uint64_t pixel = uint64_t(y) * w + x;
    Pcg32 rng = Pcg32::for_sample(scene.integrator.seed, pixel, uint64_t(s));
    SampledSpectrum lambda, pdf;
    wavelengths.sample(rng.uniform(), lambda, pdf);
    Vec2 j = rng.uniform2();
    return tracer.trace(camera.origin(), camera.direction(float(x) + j.x, float(y) + j.y), lambda, rng).rays;
  };
  uint64_t pilot_rays = 0, pilot_samples = 0;  // every 7th pixel, one sample
  for (uint64_t p = 0; p < uint64_t(w) * h; p += 7, ++pilot_samples) pilot_rays += sample(int(p % w), int(p / w), 0);
  double per_pixel = std::max(1.0, double(pilot_rays) / double(std::max<uint64_t>(1, pilot_samples)));
  int spp = std::max(1, int(std::lround(double(n) / (per_pixel * w * h))));
  Recording rec;
  rec.rays.reserve(size_t(1.1 * per_pixel * w * h * spp) + 1024);
  rec.calls.reserve(rec.rays.capacity());
  std::vector<BrdfPtr> originals;
  for (Material& m : scene.materials) {
    originals.push_back(m.brdf);
    if (m.brdf) m.brdf = std::make_shared<RecordingBrdf>(m.brdf, &rec.calls);
  }
  tracer.set_ray_log(&rec.rays);
  const int ts = std::max(1, tile_size), tiles_x = (w + ts - 1) / ts, tiles_y = (h + ts - 1) / ts;
  for (int tile = 0; tile < tiles_x * tiles_y; ++tile) {
    int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
    for (int y = y0; y < std::min(h, y0 + ts); ++y)
      for (int x = x0; x < std::min(w, x0 + ts); ++x)
        for (int s = 0; s < spp; ++s) sample(x, y, s);
  }
  tracer.set_ray_log(nullptr);
  for (size_t i = 0; i < scene.materials.size(); ++i) scene.materials[i].brdf = originals[i];
  rec.samples = uint64_t(w) * h * uint64_t(spp);
  return rec;
}

// The recorded BRDF calls replayed alone, in their order, in parallel over consecutive blocks
// of 4096: calls per second of the materials with nothing else running between them.
double brdf_calls_per_second(const std::vector<BrdfCall>& calls, int threads) {
  std::atomic<uint64_t> keep{0};  // blocks whose results add up to > 0: every call's result is used
  auto start = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, calls.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      SampledSpectrum f{};
      float acc = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const BrdfCall& c = calls[i];
        switch (c.kind) {
          case BrdfCall::Eval: c.brdf->eval(c.wi, c.wo, c.lambda, f); break;
          case BrdfCall::EvalPdf: acc += c.brdf->eval_pdf(c.wi, c.wo, c.lambda, f); break;
          case BrdfCall::SampleEval: acc += c.brdf->sample_eval(c.wi, c.u, c.lambda, f).pdf; break;
        }
        acc += f[0];
      }
      keep += acc > 0;
    });
  });
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (keep.load() == 0 && !calls.empty()) std::printf("  (every replayed BRDF call returned zero)\n");
  return double(calls.size()) / s;
}

// Bare Embree: one rtcIntersect1 or rtcOccluded1 per ray, every field set as the renderer
// sets it, in parallel over consecutive blocks of 4096 rays.
double raw_rays_per_second(const Scene& scene, const std::vector<TracedRay>& rays, int threads,
                           double* hit_fraction) {
  RTCScene handle = scene.embree->handle();
  std::atomic<uint64_t> hits{0};
  auto start = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      uint64_t h = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const TracedRay& t = rays[i];
        RTCRayHit rh;
        RTCRay& ray = rh.ray;
        ray.org_x = t.o.x;
        ray.org_y = t.o.y;
        ray.org_z = t.o.z;
        ray.dir_x = t.d.x;
        ray.dir_y = t.d.y;
        ray.dir_z = t.d.z;
        ray.tnear = 0.f;
        ray.tfar = t.tfar;
        ray.time = 0.f;
        ray.mask = 0xFFFFFFFFu;
        ray.id = 0;
        ray.flags = 0;
        if (t.shadow) {
          rtcOccluded1(handle, &ctx, &ray);
          h += ray.tfar < 0.f;
        } else {
          rh.hit.geomID = rh.hit.primID = rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(handle, &ctx, &rh);
          h += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
      }
      hits += h;
    });
  });
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (hit_fraction) *hit_fraction = double(hits) / double(rays.size());
  return double(rays.size()) / s;
}

struct Variant {
  std::string label;
  BrdfPtr brdf;  ///< null: the scene's own material
};

/// The figures of one material: medians over the rounds.
struct Figures {
  std::string label;
  double samples_per_second = 0, rays_per_second = 0, rays_per_sample = 0;
  double raw_replay = 0, raw_random = 0, raw_camera = 0, ratio_replay = 0;
  double replay_shadow = 0, replay_hit = 0;
  size_t replay_rays = 0;
  double brdf_calls_per_second = 0, brdf_calls_per_sample = 0, rays_per_recorded_sample = 0;
  uint64_t nan_samples = 0;
  double peak_mb = -1;  ///< −1: not measurable here
};

/// The kernel's peak resident set of this process (VmHWM), MB; −1 if /proc lacks it.
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

/// Reset the peak resident set to the present one (Linux >= 4.0); false if the kernel refuses.
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return bool(out);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

Figures bench_material(Scene& scene, const std::string& label, size_t nrays, int threads, int repeat,
                       const RenderOptions& ro) {
  Figures f;
  f.label = label;
  // A first render (also the warm-up), before the benchmark's own ray buffers exist: the peak
  // memory is that of loading the material and rendering with it.
  render::render(scene, ro);
  f.peak_mb = peak_rss_mb();
  Recording rec = record_renderer(scene, nrays, ro.tile_size);
  const std::vector<TracedRay>& replay = rec.rays;
  size_t shadow = 0;
  for (const auto& r : replay) shadow += r.shadow;
  auto random = make_random_rays(scene, nrays);
  raw_rays_per_second(scene, replay, threads, nullptr);  // warm-up
  // Rounds of (raw replay, raw random, render, raw random, raw replay): each round's ratio
  // uses the raw figures that bracket its render, and the median round is reported, so
  // that a burst of load from other jobs moves one round, not the figure.
  struct Round {
    double replay, random, ratio, brdf;
    RenderResult r;
  };
  std::vector<Round> rounds;
  for (int k = 0; k < repeat; ++k) {
    double replay1 = raw_rays_per_second(scene, replay, threads, &f.replay_hit);
    double random1 = raw_rays_per_second(scene, random, threads, nullptr);
    RenderResult rr = render::render(scene, ro);
    double random2 = raw_rays_per_second(scene, random, threads, nullptr);
    double replay2 = raw_rays_per_second(scene, replay, threads, nullptr);
    double brdf = brdf_calls_per_second(rec.calls, threads);
    double rep = 0.5 * (replay1 + replay2), ran = 0.5 * (random1 + random2);
    std::printf("  %s, round %d: raw replay %.2f M rays/s, renderer %.2f M rays/s (%.0f%%), %.3f M samples/s\n",
                label.c_str(), k + 1, rep * 1e-6, rr.rays_per_second * 1e-6, 100 * rr.rays_per_second / rep,
                rr.samples_per_second * 1e-6);
    rr.image = rr.variance = rr.luminance_variance = rr.mask = rr.cos_view = rr.cos_light = Image();
    rounds.push_back({rep, ran, rr.rays_per_second / rep, brdf, std::move(rr)});
  }
  std::sort(rounds.begin(), rounds.end(), [](const Round& a, const Round& b) { return a.ratio < b.ratio; });
  const Round& med = rounds[rounds.size() / 2];
  f.samples_per_second = med.r.samples_per_second;
  f.rays_per_second = med.r.rays_per_second;
  f.rays_per_sample = double(med.r.rays) / double(med.r.samples);
  f.raw_replay = med.replay;
  f.raw_random = med.random;
  f.ratio_replay = med.ratio;
  f.brdf_calls_per_second = med.brdf;
  f.brdf_calls_per_sample = double(rec.calls.size()) / double(std::max<uint64_t>(1, rec.samples));
  f.rays_per_recorded_sample = double(rec.rays.size()) / double(std::max<uint64_t>(1, rec.samples));
  f.nan_samples = med.r.nan_samples;
  f.raw_camera = raw_rays_per_second(scene, make_camera_rays(scene, nrays), threads, nullptr);
  f.replay_rays = replay.size();
  f.replay_shadow = double(shadow) / double(replay.size());
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path = "scenes/morpho.json";  // run from the repository root
  bool default_scene = true;
  int spp = 16, threads = 0, repeat = 3;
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
    if (a == "--scene") scene_path = next(), default_scene = false;
    else if (a == "--spp") spp = std::stoi(next());
    else if (a == "--threads") threads = std::stoi(next());
    else if (a == "--rays") nrays = size_t(std::stoll(next()));
    else if (a == "--repeat") repeat = std::max(1, std::stoi(next()));
    else if (a == "--measured" || a == "--analytic" || a == "--fbrdf") materials.push_back({a.substr(2), next()});
    else {
      std::fprintf(stderr, "usage: bench_render [--scene S] [--spp N] [--threads N] [--rays N] [--repeat N] "
                           "[--measured F] [--analytic \"TYPE k=v ...\"] [--fbrdf F]\n");
      return 2;
    }
  }
  if (default_scene && materials.empty())
    materials = {{"fbrdf", "out/morpho.fbrdf"}, {"analytic", "lambertian albedo=0.5"}};
  try {
    if (threads <= 0) threads = tbb::this_task_arena::max_concurrency();
    std::printf("load average at start: %s\n", load_average().c_str());
    const bool peaks = reset_peak_rss();
    SceneOptions so;
    so.spp = spp;
    so.threads = threads;
    Scene scene = load_scene(scene_path, so);
    std::printf("scene %s: %zu triangles, %dx%d, %d spp, %d threads\n", scene.path.c_str(), scene.triangle_count(),
                scene.film.width, scene.film.height, spp, threads);
    RenderOptions ro;
    ro.progress = false;
    const int mat = scene.shapes[0].material;
    if (mat < 0) fail("the scene's first shape has no material to bench");
    const std::string& mat_name = scene.materials[mat].name;

    std::vector<Figures> figures;
    {
      std::string label = scene.materials[mat].type + " (" + mat_name + ", the scene's)";
      Figures f = bench_material(scene, label, nrays, threads, repeat, ro);
      if (!peaks) f.peak_mb = -1;
      figures.push_back(f);
    }
    LoadOptions lo;
    lo.lambda_min = scene.film.lambda_min;
    lo.lambda_max = scene.film.lambda_max;
    for (const auto& [kind, arg] : materials) {
      scene.materials[mat].brdf.reset();  // the previous material leaves before the next is loaded
      malloc_trim(0);
      reset_peak_rss();
      std::string label;
      if (kind == "measured") {
        label = "measured " + arg;
        scene.materials[mat].brdf = load_measured(arg, lo);
      } else if (kind == "fbrdf") {
        label = "compressed " + arg;
        scene.materials[mat].brdf = compress::load_fbrdf(arg);
      } else {
        std::istringstream is(arg);
        std::string type, kv;
        is >> type;
        std::vector<std::string> kvs;
        while (is >> kv) kvs.push_back(kv);
        label = "analytic " + arg;
        scene.materials[mat].brdf = make_model(type, ModelParams::parse(kvs, "--analytic"));
      }
      Figures f = bench_material(scene, label, nrays, threads, repeat, ro);
      if (!peaks) f.peak_mb = -1;
      figures.push_back(f);
    }

    std::printf("\nmedian of %d rounds, shapes[0]'s material (%s) as given; load average at end: %s\n", repeat,
                mat_name.c_str(), load_average().c_str());
    std::printf("%-44s %10s %10s %9s %11s %9s %11s %11s %9s\n", "material", "M smp/s", "M rays/s", "rays/smp",
                "raw replay", "% of raw", "raw random", "raw camera", "peak MB");
    for (const Figures& f : figures) {
      std::printf("%-44s %10.3f %10.2f %9.2f %11.2f %8.0f%% %11.2f %11.2f %9.0f\n", f.label.c_str(),
                  f.samples_per_second * 1e-6, f.rays_per_second * 1e-6, f.rays_per_sample, f.raw_replay * 1e-6,
                  100 * f.ratio_replay, f.raw_random * 1e-6, f.raw_camera * 1e-6, f.peak_mb);
      if (f.nan_samples) std::printf("  (%llu NaN samples)\n", (unsigned long long)f.nan_samples);
    }
    // Where a sample's time goes: its rays at bare Embree's rate, its BRDF calls as the replay
    // times them, and the rest — what the % of raw leaves to the renderer's own code.
    std::printf("\nper sample, in ns of one core (wall time x %d threads): its rays at bare Embree's rate, its\n"
                "BRDF calls (eval, eval_pdf, sample_eval, recorded with the rays) replayed alone, and the rest\n"
                "(camera, wavelengths, frames, lights, film):\n", threads);
    std::printf("%-44s %10s %10s %10s %10s %13s %14s\n", "material", "ns/sample", "Embree ns", "BRDF ns", "rest ns",
                "other/Embree", "raw % ceiling");
    for (const Figures& f : figures) {
      const double total = threads / f.samples_per_second * 1e9;
      const double embree = threads * f.rays_per_sample / f.raw_replay * 1e9;
      const double brdf = f.brdf_calls_per_second > 0 ? threads * f.brdf_calls_per_sample / f.brdf_calls_per_second * 1e9 : 0;
      std::printf("%-44s %10.0f %10.0f %10.0f %10.0f %12.2fx %13.0f%%\n", f.label.c_str(), total, embree, brdf,
                  total - embree - brdf, (total - embree) / embree, 100 * embree / (embree + brdf));
    }
    std::printf("(>= 70%% of raw needs other/Embree <= 0.43; the ceiling is the %% of raw with the rest free,\n"
                " the material's calls costing what they cost alone)\n");
    std::printf("BRDF calls per sample: ");
    for (const Figures& f : figures)
      std::printf("%s%.2f (%.2f rays)", &f == &figures[0] ? "" : "; ", f.brdf_calls_per_sample, f.rays_per_recorded_sample);
    std::printf("\n");
    std::printf("replayed rays per material: ");
    for (const Figures& f : figures)
      std::printf("%s%zu (%.0f%% shadow, %.0f%% hit or occluded)", &f == &figures[0] ? "" : "; ", f.replay_rays,
                  100 * f.replay_shadow, 100 * f.replay_hit);
    std::printf("\n%% of raw: the renderer's rays/s over bare Embree's on the same rays (issue 12's target: >= 70%%)\n");
    if (!peaks) std::printf("peak memory: /proc/self/clear_refs refused, not measured\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_render: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
