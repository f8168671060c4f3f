// `facet render SCENE.json [-o OUT] [--spp N] [--first-sample N] [--threads N] [--seed N]`:
// render a scene file with the spectral path tracer and write OUT.exr (linear, with metadata
// and the per-sample variance) and OUT.png (sRGB). --first-sample renders one part of a larger
// render (sample indices [N, N + spp)); `facet merge` joins the parts.
// A thin wrapper over renderer/render.h. The whole scene and the output (-o or film.output:
// OUT.exr and OUT.png writable, neither a folder) are checked before anything is loaded, and
// the two files replace existing ones only once both are written.
#include <cstdio>

#include "app/commands.h"
#include "renderer/image/image.h"
#include "brdf/util/progress.h"
#include "renderer/image/render_files.h"
#include "renderer/render.h"

namespace facet::app {

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "render a scene file (spectral path tracer) to EXR + PNG");
  struct Args {
    std::string scene, output;
    int spp = 0, threads = -1, width = 0, height = 0, first_sample = 0;
    long long seed = -1;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("scene", args->scene, "scene file (JSON, see scenes/README.md)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "output path without extension (default: the scene's film.output)");
  cmd->add_option("--spp", args->spp, "samples per pixel (default: the scene's)")->check(CLI::Range(1, 1 << 24));
  cmd->add_option("--first-sample", args->first_sample,
                  "first sample index: render samples [N, N + spp) of a render split into parts "
                  "(same seed; join them with facet merge)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", args->threads, "threads (0: every core; more than the machine has: capped; default: the scene's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "random seed (default: the scene's)")->check(CLI::Range(0LL, (1LL << 62)));
  cmd->add_option("--width", args->width, "image width (default: the scene's)")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", args->height, "image height (default: the scene's)")->check(CLI::Range(1, 16384));
  cmd->callback([args] {
    render::require_image_io();  // a missing image module fails now, not after the work
    render::SceneOptions so;
    if (args->spp > 0) so.spp = args->spp;
    if (args->threads >= 0) so.threads = capped_threads(args->threads);
    if (args->seed >= 0) so.seed = uint64_t(args->seed);
    if (args->width > 0) so.width = args->width;
    if (args->height > 0) so.height = args->height;
    if (!args->output.empty()) so.output = args->output;
    render::Scene scene = render::load_scene(args->scene, so);
    std::fprintf(stderr, "facet render: %s: %zu shapes, %zu triangles, %zu materials\n", scene.path.c_str(),
                 scene.shapes.size(), scene.triangle_count(), scene.materials.size());
    for (const auto& m : scene.materials)
      std::fprintf(stderr, "  material %s: %s\n", m.name.c_str(), m.brdf->describe().c_str());
    render::RenderOptions ro;
    ro.progress = progress_enabled();
    ro.first_sample = args->first_sample;
    render::RenderResult r = render::render(scene, ro);
    render::write_render_outputs(r, scene, scene.film.output);
    std::printf("%s\n", render::summary_line(r).c_str());
    std::printf("wrote %s.exr and %s.png\n", render::render_stem(scene.film.output).c_str(), render::render_stem(scene.film.output).c_str());
  });
}

}  // namespace facet::app
