// `facet fit IN -o OUT.fbrdf [--preset P | --target-error X] [--report DIR] [--lambda-min X
// --lambda-max Y] [--threads N]`: compress a BRDF into the factored microfacet model of
// METHOD.md and write it as .fbrdf; prints size, ratio, BRDF-space errors, times and memory.
// --target-error walks the presets from the smallest (compress::preset_ladder) and keeps the
// first whose BRDF-space error on the validation pairs (nrmse_cos over all pairs) is at most X;
// if none is, it fails naming each preset's error and writes nothing.
// IN is any material file facet reads; `--model NAME --param k=v ...` fits an analytic model
// instead (at --wavelengths, default 550 nm). `--residual TH,PH,TD,PD[,RANK]` adds a residual
// table of that grid (θh', φh, θd, φd nodes) and spectral rank (default 4) to the preset's
// model (compress/residual.h; `fine` has one of 24,12,16,6,4). `--correction M` (an RGL input)
// writes a corrected fit instead (compress/corrected_fit.h): the fit, seen through the file's
// own parameterisation, with a luminance correction of M × M per incidence.
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "app/commands.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/util/error.h"
#include "brdf/util/progress.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "compress/metrics.h"

namespace facet::app {

void add_fit_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fit", "compress a BRDF into the factored model (.fbrdf)");
  struct Args {
    std::string input, output, preset = "default", report, model;
    std::vector<std::string> params;
    std::vector<float> wavelengths;
    float lambda_min = 0.f, lambda_max = 1e30f;
    int threads = 0, validation = 16384;
    double band_tol = -1;
    uint32_t correction = 0;
    double target = 0;
    std::vector<int> residual;
  };
  static Args a;
  cmd->add_option("input", a.input, "material file (.bsdf, .binary, .fbrdf)");
  cmd->add_option("-o,--output", a.output, "output .fbrdf file")->required();
  auto* preset = cmd->add_option("--preset", a.preset, "paper | tiny | default | fine")
                     ->check(CLI::IsMember(compress::preset_names()));
  cmd->add_option("--target-error", a.target,
                  "the smallest of tiny, default, fine whose BRDF-space error (nrmse_cos on the validation pairs) is at most this")
      ->check(CLI::PositiveNumber)
      ->excludes(preset);
  cmd->add_option("--report", a.report, "directory for fit_report.json, fit_bands.csv, fit_trace.csv");
  cmd->add_option("--lambda-min", a.lambda_min, "shortest wavelength needed (nm)");
  cmd->add_option("--lambda-max", a.lambda_max, "longest wavelength needed (nm)");
  cmd->add_option("--band-tol", a.band_tol,
                  "fit only the bands the data need, each band left out within this of linear interpolation between "
                  "its kept neighbours (log metric; 0: every band; default: the preset's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a.threads, "worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--model", a.model, "fit an analytic model instead of a file");
  cmd->add_option("--param", a.params, "model parameter key=value (repeatable)");
  cmd->add_option("--wavelengths", a.wavelengths, "wavelengths (nm) to fit an analytic model at")->delimiter(',');
  cmd->add_option("--validation-pairs", a.validation, "direction pairs for the BRDF-space errors")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--residual", a.residual,
                  "add a residual table TH,PH,TD,PD[,RANK]: nodes in theta_h', phi_h, theta_d, phi_d and its spectral "
                  "rank (default 4); written as .fbrdf version 7")
      ->delimiter(',')
      ->expected(4, 5)
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--correction", a.correction,
                  "an RGL input: write a corrected fit (the fit through the file's parameterisation, a luminance "
                  "correction of M x M per incidence, 2 .. the file's data nodes, at most 64)")
      ->check(CLI::Range(2u, compress::kMaxCorrectionGrid));
  cmd->callback([] {
    if (a.input.empty() == a.model.empty()) fail("facet fit: give either an input file or --model NAME");
    if (a.correction && !a.model.empty()) fail("facet fit: --correction needs an RGL input file, not --model");
    if (a.correction) compress::check_correctable(a.input, a.correction);  // before minutes of fitting
    compress::FitOptions o;
    o.preset = a.preset;
    o.lambda_min = a.lambda_min;
    o.lambda_max = a.lambda_max;
    o.threads = capped_threads(a.threads);
    o.progress = progress_enabled();
    o.validation_pairs = a.validation;
    o.band_tol = a.band_tol;
    if (!a.residual.empty()) {
      if (a.residual.size() < 4) fail("facet fit: --residual needs TH,PH,TD,PD[,RANK], got ", a.residual.size(), " numbers");
      o.residual.theta_h = a.residual[0];
      o.residual.phi_h = a.residual[1];
      o.residual.theta_d = a.residual[2];
      o.residual.phi_d = a.residual[3];
      if (a.residual.size() > 4) {
        if (a.residual[4] > compress::kMaxResidualRank)
          fail("facet fit: --residual rank ", a.residual[4], " (at most ", compress::kMaxResidualRank, ")");
        o.residual.max_rank = a.residual[4];
      }
      const uint64_t nodes = uint64_t(a.residual[0]) * a.residual[1] * a.residual[2] * a.residual[3];
      if (nodes > (uint64_t(1) << 26)) fail("facet fit: --residual grid of ", nodes, " nodes (at most 2^26)");
    }
    BrdfPtr brdf;
    if (!a.model.empty()) {
      brdf = make_model(a.model, ModelParams::parse(a.params, "--param"));
      o.input_name = "model " + a.model;
      o.wavelengths = a.wavelengths;
      if (o.wavelengths.empty() && a.lambda_max < 1e29f) {
        for (float l = std::max(a.lambda_min, 1.f); l <= a.lambda_max + 1e-3f; l += 10.f) o.wavelengths.push_back(l);
      }
    } else {
      if (!a.params.empty() || !a.wavelengths.empty()) fail("facet fit: --param and --wavelengths go with --model");
      LoadOptions lo;
      lo.lambda_min = a.lambda_min;
      lo.lambda_max = a.lambda_max;
      brdf = compress::load_material_file(a.input, lo);
      o.input_name = a.input;
      o.input_file = a.input;
    }
    // What can fail after minutes of fitting is checked before: the report folder can be made,
    // the output's folder exists. The report is written before the .fbrdf, so a failure leaves
    // an existing .fbrdf as it was.
    if (!a.report.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(a.report, ec);
      if (ec || !std::filesystem::is_directory(a.report))
        fail(a.report, ": cannot create the report folder (", ec ? ec.message() : "not a folder", ")");
    }
    compress::check_fit_output(a.output);
    compress::FitResult r;
    if (a.target > 0)
      r = compress::fit_to_target(*brdf, o, a.target, [](const std::string& line) { std::cerr << "facet fit: " << line << "\n"; });
    else
      r = compress::fit_brdf(*brdf, o);
    if (!a.report.empty()) r.report.write(a.report);
    if (a.correction) {
      // The fit goes to a temporary .fbrdf, which the corrected fit holds, then is removed.
      const std::string tmp = (std::filesystem::temp_directory_path() /
                               ("facet-fit-" + std::to_string(::getpid()) + ".fbrdf")).string();
      struct Remove {
        std::string path;
        ~Remove() { std::filesystem::remove(path); }
      } remove{tmp};
      compress::save_fit(r, tmp);
      compress::CorrectionOptions co;
      co.grid = a.correction;
      co.progress = progress_enabled();
      const compress::CorrectedFitStats st = compress::write_corrected_fit(a.input, tmp, a.output, co);
      std::cout << r.report.text() << "corrected   luminance correction " << st.grid << " x " << st.grid << " per incidence ("
                << st.incidences << "): ln(file / fit) " << st.log_rms_before << " RMS over nodes before, "
                << st.log_rms_after << " after, " << st.seconds << " s\n"
                << "wrote       " << a.output << " (a corrected fit, " << st.bytes << " bytes: the fit's " << st.fit_bytes
                << ", ndf and correction)\n";
    } else {
      compress::save_fit(r, a.output);
      std::cout << r.report.text() << "wrote       " << a.output << "\n";
    }
    if (!a.report.empty())
      std::cout << "report      " << a.report << "/fit_report.json, fit_bands.csv, fit_trace.csv\n";
    if (r.report.bound_checked && !r.report.bound.ok())
      std::cerr << "facet: warning: the fit exceeds " << compress::kFitBoundFactor
                << "x its data's largest value off the grid (see 'bound' above)\n";
  });
}

}  // namespace facet::app
