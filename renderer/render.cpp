// Rendering a scene over tiles in parallel (see render.h).
#include "renderer/render.h"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "brdf/util/error.h"
#include "brdf/util/memory.h"
#include "brdf/util/progress.h"
#include "renderer/film/camera.h"
#include "renderer/film/spectral_film.h"
#include "renderer/image/render_files.h"
#include "renderer/integrator/path_tracer.h"

namespace facet::render {

int thread_count(int requested) {
  const int cores = std::max(1, tbb::this_task_arena::max_concurrency());
  return requested <= 0 || requested > cores ? cores : requested;
}

RenderResult render(const Scene& scene, const RenderOptions& opt) {
  const int w = scene.film.width, h = scene.film.height;
  const int spp = opt.spp > 0 ? opt.spp : scene.integrator.spp;
  const int threads = thread_count(opt.threads >= 0 ? opt.threads : scene.integrator.threads);
  if (w < 1 || h < 1 || spp < 1) fail("render: resolution and spp must be ≥ 1");
  if (!scene.embree) fail("render: the scene has no Embree BVH (build it with load_scene)");
  const uint64_t seed = opt.seed >= 0 ? uint64_t(opt.seed) : scene.integrator.seed;
  const int first_sample = opt.first_sample;
  if (first_sample < 0 || first_sample > std::numeric_limits<int>::max() - spp)
    fail("render: first sample ", first_sample, " + ", spp, " spp is outside [0, 2^31)");

  PinholeCamera camera(scene.camera, w, h);
  WavelengthSampler wavelengths(scene.film.lambda_min, scene.film.lambda_max);
  PathTracer tracer(scene);
  require_memory(film_render_bytes(w, h), str("render: the film ", w, "×", h));
  std::vector<PixelAccumulator> acc(size_t(w) * h);

  const int ts = std::max(1, opt.tile_size);
  const int tiles_x = (w + ts - 1) / ts, tiles_y = (h + ts - 1) / ts;
  std::atomic<uint64_t> rays{0}, nans{0};
  Progress progress(opt.label, uint64_t(w) * h * spp, "samples", opt.progress);
  auto start = std::chrono::steady_clock::now();

  auto in_mask = [&](int material) {
    const auto& m = opt.mask_materials;
    return m.empty() || std::find(m.begin(), m.end(), material) != m.end();
  };
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const tbb::blocked_range<int>& r) {
      for (int tile = r.begin(); tile != r.end(); ++tile) {
        int x0 = (tile % tiles_x) * ts, y0 = (tile / tiles_x) * ts;
        int x1 = std::min(w, x0 + ts), y1 = std::min(h, y0 + ts);
        uint64_t tile_rays = 0, tile_nans = 0;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            uint64_t pixel = uint64_t(y) * w + x;
            PixelAccumulator& a = acc[pixel];
            for (int s = 0; s < spp; ++s) {
              Pcg32 rng = Pcg32::for_sample(seed, pixel, uint64_t(first_sample) + uint64_t(s));
              SampledSpectrum lambda, pdf;
              wavelengths.sample(rng.uniform(), lambda, pdf);
              Vec2 j = rng.uniform2();
              Vec3 dir = camera.direction(float(x) + j.x, float(y) + j.y);
              PathSample ps = tracer.trace(camera.origin(), dir, lambda, rng);
              tile_rays += ps.rays;
              Rgb c = sample_to_srgb(ps.radiance, lambda, pdf);
              if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
                ++tile_nans;  // dropped: counts as a zero sample
                c = {0, 0, 0};
              }
              for (int k = 0; k < 3; ++k) {
                a.sum[k] += c[k];
                a.sum_sq[k] += double(c[k]) * c[k];
              }
              const double y = luminance_of(c);
              a.sum_sq_y += y * y;
              if (ps.hit_object && in_mask(ps.first_material)) {
                a.mask += 1;
                a.cos_view += ps.cos_view;
              }
              if (ps.has_cos_light) {
                a.cos_light += ps.cos_light;
                ++a.cos_light_count;
              }
            }
          }
        rays += tile_rays;
        nans += tile_nans;
        progress.add(uint64_t(x1 - x0) * (y1 - y0) * spp);
      }
    });
  });
  progress.done();
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  scene.embree->check();

  RenderResult res;
  res.image = Image(w, h, 3);
  res.variance = Image(w, h, 3);
  res.luminance_variance = Image(w, h, 1);
  res.mask = Image(w, h, 1);
  res.cos_view = Image(w, h, 1);
  res.cos_light = Image(w, h, 1);
  for (size_t p = 0; p < acc.size(); ++p) {
    const PixelAccumulator& a = acc[p];
    for (int k = 0; k < 3; ++k) {
      double mean = a.sum[k] / spp;
      res.image.pixels[3 * p + k] = float(mean);
      double var = spp > 1 ? std::max(0.0, (a.sum_sq[k] - spp * mean * mean) / (spp - 1)) : 0.0;
      res.variance.pixels[3 * p + k] = float(var);
    }
    const double mean_y = luminance_of(a.sum) / spp;
    res.luminance_variance.pixels[p] =
        spp > 1 ? float(std::max(0.0, (a.sum_sq_y - spp * mean_y * mean_y) / (spp - 1))) : 0.f;
    res.mask.pixels[p] = float(a.mask / spp);
    res.cos_view.pixels[p] = a.mask > 0 ? float(a.cos_view / a.mask) : 0.f;
    res.cos_light.pixels[p] = a.cos_light_count ? float(a.cos_light / a.cos_light_count) : 0.f;
  }
  res.spp = spp;
  res.first_sample = first_sample;
  res.samples = uint64_t(w) * h * spp;
  res.rays = rays;
  res.nan_samples = nans;
  res.seconds = seconds;
  res.rays_per_second = seconds > 0 ? double(res.rays) / seconds : 0;
  res.samples_per_second = seconds > 0 ? double(res.samples) / seconds : 0;
  res.threads = threads;
  res.seed = seed;
  return res;
}

void write_render_outputs(const RenderResult& r, const Scene& scene, const std::string& stem) {
  ImageMetadata meta;
  meta["facet:spp"] = std::to_string(r.spp);
  meta["facet:first_sample"] = std::to_string(r.first_sample);
  meta["facet:sample_ranges"] = format_sample_ranges({{r.first_sample, int64_t(r.first_sample) + r.spp}});
  meta["facet:time_s"] = str(r.seconds);
  meta["facet:scene"] = scene.path;
  meta["facet:scene_hash"] = scene.file_hash;
  meta["facet:seed"] = std::to_string(r.seed);
  meta["facet:nan_samples"] = std::to_string(r.nan_samples);
  meta["facet:rays"] = std::to_string(r.rays);
  meta["facet:rays_per_s"] = str(r.rays_per_second);
  meta["facet:lambda_range_nm"] = str(scene.film.lambda_min, "-", scene.film.lambda_max);
  meta["facet:exposure"] = exact_number_text(scene.film.exposure);
  meta["facet:threads"] = std::to_string(r.threads);
  std::string materials;
  for (const auto& m : scene.materials) materials += (materials.empty() ? "" : "; ") + m.name + "=" + m.brdf->describe();
  meta["facet:materials"] = materials;
  write_render_files(stem, r.image, r.variance, r.luminance_variance, meta, scene.film.exposure);
}

std::string summary_line(const RenderResult& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d×%d, %d spp, %d threads: %.2f s, %.2f M rays/s, %.3f M samples/s, %llu NaN/Inf samples dropped",
                r.image.width, r.image.height, r.spp, r.threads, r.seconds, r.rays_per_second * 1e-6,
                r.samples_per_second * 1e-6, (unsigned long long)r.nan_samples);
  return buf;
}

}  // namespace facet::render
