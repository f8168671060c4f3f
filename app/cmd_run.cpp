// `facet run SCENE.json [-o DIR]`: the main job — fit (cached) every measured material the
// scene uses, render reference and compressed, compare, sweep spp, and write report.md;
// with --frontier, the same per preset (frontier.h).
#include <cstdio>

#include "app/commands.h"
#include "renderer/image/image.h"
#include "brdf/util/progress.h"
#include "compress/presets.h"
#include "analysis/run/scene_run.h"

namespace facet::app {

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "fit, render measured and compressed, compare, report");
  static analysis::RunOptions opt;
  cmd->add_option("scene", opt.scene, "scene file (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", opt.out_dir, "output folder")->capture_default_str();
  cmd->add_option("--cache", opt.cache_dir, "fit cache folder (default: OUT/cache)");
  cmd->add_option("--preset", opt.preset, "compression preset: paper, tiny, default or fine")
      ->capture_default_str()
      ->check(CLI::IsMember(compress::preset_names()));
  cmd->add_option("--spp", opt.spp, "samples per pixel of the two compared renders (default: the scene's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--truth-spp", opt.truth_spp, "spp of the high-spp measured render the sweep is measured against (default: 4 x spp)")
      ->check(CLI::Range(2, 1 << 24).description("at least 2 (the noise estimate needs a sample variance)"))
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sweep-max", opt.sweep_max_spp, "largest spp of the error-vs-time sweep (default: spp)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--frontier", opt.frontier,
                  "also fit and render with each of these presets (all: tiny, default, fine and paper; or a "
                  "comma-separated list) and report size against compression error per preset");
  cmd->add_option("--threads", opt.threads, "threads (0: every core; more than the machine has: capped)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([] {
    render::require_image_io();  // a missing image module fails now, not after the work
    opt.threads = capped_threads(opt.threads);
    opt.progress = progress_enabled();
    auto report = analysis::run_scene(opt);
    std::printf("facet run: report %s/report.md, images %s/{reference,compressed}.{exr,png}, "
                "heatmap %s/heatmap.png%s\n",
                opt.out_dir.c_str(), opt.out_dir.c_str(), opt.out_dir.c_str(),
                opt.frontier.empty() ? "" : (", frontier " + opt.out_dir + "/frontier.png").c_str());
  });
}

}  // namespace facet::app
