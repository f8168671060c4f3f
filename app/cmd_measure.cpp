// `facet measure --model NAME [--param k=v ...] [--preset database|small] [--rgb]
//  [--isotropic|--anisotropic] [--reduction 1|2|4] [--merl-max-theta DEG] -o FILE.bsdf|FILE.binary`: virtual
// acquisition of an analytic model into an RGL measured-BSDF file (Dupuy & Jakob 2018;
// brdf/rgl/acquisition.h) or a MERL file (the model tabulated at the MERL bin centres,
// brdf/merl/merl_brdf.h; isotropic RGB by definition of the format).
#include <cstdio>

#include "app/commands.h"
#include "renderer/image/output_files.h"
#include "brdf/measured_writer.h"
#include "brdf/model_registry.h"
#include "brdf/util/progress.h"

namespace facet::app {

void add_measure_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("measure", "virtual acquisition: measure an analytic model "
                                            "into an RGL .bsdf or MERL .binary file");
  static std::string model, preset = "database", out;
  static std::vector<std::string> params;
  static bool rgb = false, isotropic = false, anisotropic = false;
  static int reduction = 1;
  static float merl_max_theta = 90.f;
  cmd->add_option("--model", model, "analytic model (see the list below)")->required();
  cmd->add_option("--param", params, "model parameter key=value (repeatable)");
  cmd->add_option("--preset", preset, "database (195 bands, 8 theta_i x 16 phi_i, ~111 MB) or "
                                      "small (a few hundred KB, for tests)")
      ->check(CLI::IsMember({"database", "small"}));
  cmd->add_flag("--rgb", rgb, "write linear RGB instead of spectra");
  auto* iso = cmd->add_flag("--isotropic", isotropic, "one phi_i; the model is measured at phi_i = 0");
  cmd->add_flag("--anisotropic", anisotropic, "16 phi_i (the default)")->excludes(iso);
  cmd->add_option("--reduction", reduction, "anisotropic: phi_i covers 2pi/reduction; valid "
                                            "only for models with that symmetry (checked)")
      ->check(CLI::IsMember({1, 2, 4}));
  cmd->add_option("--merl-max-theta", merl_max_theta,
                  "MERL output: cells with theta_i or theta_o beyond this (degrees) are written as "
                  "no-data, like the grazing holes of the measured files")
      ->check(CLI::Range(1.f, 90.f));
  cmd->add_option("-o,--output", out, "output file (.bsdf or .binary)")->required();
  std::string names;
  for (const auto& m : list_models()) names += "\n  " + m.name + ": " + m.summary;
  cmd->footer("Models:" + names);
  cmd->callback([] {
    render::check_output_path(out, "-o");  // a folder, or a folder that cannot be written: now, not after the work
    MeasuredWriteOptions o;
    o.preset = preset;
    o.rgb = rgb;
    o.isotropic = isotropic;
    o.reduction = reduction;
    o.merl_max_theta = merl_max_theta;
    o.progress = progress_enabled();
    MeasuredWriteResult r = measure_model("facet measure", model, params, "--param", out, o);
    std::printf("wrote %s: %s, %.1f MB in %.1f s\n", out.c_str(), r.layout.c_str(), r.bytes / 1e6, r.seconds);
  });
}

}  // namespace facet::app
