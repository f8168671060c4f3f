// `facet merge A.exr B.exr ... -o OUT`: merge renders of disjoint sample ranges of one scene
// (`facet render --first-sample N`, same seed) into one render, OUT.exr + OUT.png, as if it
// had been rendered at once: the spp-weighted mean, the exact pooled per-sample variance and
// the summed spp and NaN count (renderer/merge/render_merge.h). Every input is checked before
// anything is written, and the two outputs change together: both are written to temporaries,
// a journal (.OUT.pair-journal) naming them is the commit point, then they are renamed into
// place, so that a merge killed at any point leaves the previous OUT.exr + OUT.png or the new
// pair as facet's readers see them (they complete a journal a killed merge left;
// renderer/image/render_files.h, output_files.h).
#include <cstdio>

#include "app/commands.h"
#include "renderer/image/image.h"
#include "brdf/util/error.h"
#include "renderer/image/output_files.h"
#include "renderer/image/render_files.h"
#include "renderer/merge/render_merge.h"

namespace facet::app {

void add_merge_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("merge", "merge renders of disjoint sample ranges (--first-sample) into one");
  struct Args {
    std::vector<std::string> inputs;
    std::string output;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("inputs", args->inputs, "render EXRs of one scene and seed (facet render or facet merge outputs)")
      ->required()
      ->expected(1, -1);
  cmd->add_option("-o,--output", args->output, "output path without extension (writes OUT.exr and OUT.png)")->required();
  cmd->callback([args] {
    render::require_image_io();  // a missing image module fails now, not after the work
    // The outputs first: writable, and neither of them one of the parts.
    const std::string stem = render::render_stem(args->output);
    render::check_render_outputs(stem, "-o");
    for (const auto& in : args->inputs)
      for (const char* ext : {".exr", ".png"})
        if (render::same_file(stem + ext, in))
          throw Error(str("-o: ", stem, ext, " is also an input; refusing to overwrite it"));
    render::MergedRender m = render::merge_render_files(args->inputs);
    render::write_merged_render(m, args->output);
    std::printf("merged %zu renders: %d×%d, %lld spp (samples %s), %llu NaN/Inf samples dropped\n",
                args->inputs.size(), m.mean.width, m.mean.height, (long long)m.spp,
                m.meta.at("facet:sample_ranges").c_str(), (unsigned long long)m.nan_samples);
    std::printf("wrote %s.exr and %s.png\n", render::render_stem(args->output).c_str(), render::render_stem(args->output).c_str());
  });
}

}  // namespace facet::app
