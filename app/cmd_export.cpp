// `facet export IN -o OUT.bsdf|OUT.binary [--preset database|small]`: any material facet reads
// (.fbrdf, .bsdf, .binary) written as a measured file other renderers read, by the virtual
// acquisition `facet measure` does for analytic models (brdf/measured_writer.h): an RGL .bsdf
// (reduction 1, spectral at the input's own bands where it is spectral, RGB where it is RGB,
// isotropic where it is; pbrt-v4's `measured` material reads spectral files, Mitsuba 3's
// `measured` plugin both) or, for an isotropic material, a MERL .binary (RGB: a spectral input's
// colour under D65; the input's no-data cells stay no-data).
#include <cstdio>

#include "app/commands.h"
#include "renderer/image/output_files.h"
#include "brdf/measured_writer.h"
#include "brdf/util/error.h"
#include "brdf/util/progress.h"
#include "compress/compress.h"

namespace facet::app {

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "write any material file as an RGL .bsdf or MERL .binary "
                                           "(virtual acquisition) for other renderers");
  static std::string in, out, preset = "database";
  cmd->add_option("input", in, "material file (.fbrdf, .bsdf, .binary)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", out, "output file: .bsdf (RGL) or .binary (MERL, isotropic only)")->required();
  cmd->add_option("--preset", preset, "RGL acquisition grid: database (8 theta_i x 16 phi_i, data 32^2, "
                                      "as the RGL database) or small")
      ->check(CLI::IsMember({"database", "small"}));
  cmd->callback([] {
    const MeasuredOutput target(out);  // an unknown extension is refused before the input is read
    render::check_output_path(out, "-o");  // a folder, or a folder that cannot be written: now, not after the work
    BrdfPtr material = compress::load_material_file(in);
    MeasuredWriteOptions o = export_options(*material, in, target, preset);
    o.progress = progress_enabled();
    MeasuredWriteResult r = write_measured(*material, target, o);
    std::printf("wrote %s: %s, %.2f MB in %.1f s\n", out.c_str(), r.layout.c_str(), r.bytes / 1e6, r.seconds);
  });
}

}  // namespace facet::app
