// The renderer's public API (what `facet render` and `facet run` build on):
//   Scene s = load_scene("scenes/morpho.json", {.mode = MaterialMode::Compressed, ...});
//   RenderResult r = render(s, {});
//   write_render_outputs(r, s, "out/morpho_ref");   // out/morpho_ref.exr + .png
// load_scene (scene/scene_loader.h) parses the scene file and loads only the materials its
// shapes use; SceneOptions swaps measured materials for compressed ones and overrides spp,
// seed, threads, resolution and output. render() traces the image in parallel over tiles,
// deterministically for a given seed whatever the thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/image/image.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/scene_loader.h"

namespace facet::render {

struct RenderOptions {
  int threads = -1;       ///< −1: the scene's setting (0 = every core)
  int spp = -1;           ///< −1: the scene's setting
  int64_t seed = -1;      ///< −1: the scene's setting (e.g. independent renders in an spp sweep)
  /// Trace sample indices [first_sample, first_sample + spp): a sample's random numbers depend
  /// only on (seed, pixel, sample index), so renders of disjoint ranges with one seed are
  /// independent parts of one render, merged exactly by `facet merge` (image/render_files.h).
  int first_sample = 0;
  bool progress = true;   ///< draw a progress bar (if progress bars are enabled)
  std::string label = "render";
  int tile_size = 16;
  /// Material indices that count as "object" in RenderResult::mask (empty: every shape).
  std::vector<int> mask_materials;
};

struct RenderResult {
  Image image;     ///< linear sRGB, RGB, the mean over samples (NaN/Inf samples count as 0)
  Image variance;  ///< per-pixel sample variance of one sample's RGB (divide by spp for the mean's)
  Image luminance_variance;  ///< 1 channel: the same of one sample's luminance Y = 0.2126 R +
                             ///< 0.7152 G + 0.0722 B (with the channels' covariances, which
                             ///< the RGB variances alone lack)
  Image mask;      ///< 1 channel: fraction of samples whose camera ray hit a shape (one of
                   ///< RenderOptions::mask_materials if given)
  Image cos_view;  ///< 1 channel: mean |cos| of the view direction to the first hit's shading normal
  Image cos_light; ///< 1 channel: mean |cos| of the first NEE direction to that normal (0: none)
  int spp = 0;
  int first_sample = 0;  ///< the samples traced are [first_sample, first_sample + spp)
  uint64_t samples = 0, rays = 0, nan_samples = 0;
  double seconds = 0, rays_per_second = 0, samples_per_second = 0;
  int threads = 0;
  uint64_t seed = 0;
};

/// Threads a render (or fit) uses for a request: 0 (or less) means every core, and more than
/// the machine's cores is capped at them (the scheduler cannot run more at once, and a huge
/// thread pool only costs memory).
int thread_count(int requested);

RenderResult render(const Scene& scene, const RenderOptions& options = {});

/// Write `stem`.exr (linear, float; the mean and a "variance" layer with R, G, B and Y; metadata: spp, sample
/// range, time, scene, seed, NaN count, sensor range, exposure — image/render_files.h) and
/// `stem`.png (sRGB, the film's exposure). Folders are created.
void write_render_outputs(const RenderResult& result, const Scene& scene, const std::string& stem);


/// One line: "256×256, 64 spp, 2 threads: 3.1 s, 12.3 M rays/s, 1.3 M samples/s, 0 NaN".
std::string summary_line(const RenderResult& result);

}  // namespace facet::render
