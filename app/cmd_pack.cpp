// `facet pack IN.bsdf -o OUT [--rank K] [--norm cie|flat]`: a spectral RGL file re-encoded as
// a spectral pack (brdf/rgl/spectral_pack.h): the file's own tables with its spectra as a
// rank-K basis across bands, read by every facet command and scene as the file itself is.
// `facet pack IN.bsdf -o OUT --fit FIT.fbrdf [--correction M]`: a fit of the file seen through
// the file's own parameterisation with a luminance correction of M × M per incidence
// (compress/corrected_fit.h), read by every facet command and `fbrdf` scene material.
// `facet pack --unpack IN -o OUT.bsdf`: a pack or corrected fit decoded into a plain RGL .bsdf
// for pbrt-v4's and Mitsuba 3's `measured` readers.
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "brdf/rgl/spectral_pack.h"
#include "compress/corrected_fit.h"
#include "renderer/image/output_files.h"

namespace facet::app {

void add_pack_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("pack", "re-encode a spectral RGL .bsdf as a spectral pack (its own tables, "
                                         "the spectra as a rank-K basis), or --unpack one into a plain .bsdf");
  static std::string in, out, norm = "cie", fit;
  static int rank = 6;
  static uint32_t grid = 8, ndf_side = 64;
  static bool unpack = false;
  cmd->add_option("input", in, "a spectral RGL .bsdf (or, with --unpack, a spectral pack)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", out, "output file")->required();
  cmd->add_option("--rank", rank, "basis vectors across bands (1 .. 64, at most the file's bands)")
      ->check(CLI::Range(1, kMaxPackRank));
  cmd->add_option("--norm", norm, "cie: fit the basis in the norm the eye sees under D65; flat: every band alike")
      ->check(CLI::IsMember({"cie", "flat"}));
  auto* fit_opt = cmd->add_option("--fit", fit, "instead of a pack: this fit of the file (.fbrdf), seen through the file's "
                                "parameterisation, with a luminance correction (a corrected fit)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--correction", grid, "with --fit: the correction's nodes a side per incidence (2 .. the file's data "
                                        "nodes, at most 64)")
      ->check(CLI::Range(2u, compress::kMaxCorrectionGrid))
      ->needs(fit_opt);
  cmd->add_option("--ndf-side", ndf_side, "with --fit: the stored ndf's nodes a side at most (the file's resampled)")
      ->check(CLI::Range(2u, 4096u))
      ->needs(fit_opt);
  cmd->add_flag("--unpack", unpack, "decode a spectral pack or corrected fit into a plain RGL .bsdf");
  cmd->callback([] {
    render::check_output_path(out, "-o");
    if (unpack) {
      const char* what = compress::is_corrected_fit(in) ? "corrected fit" : "pack";
      const uint64_t bytes = compress::unpack_to_rgl(in, out);
      std::printf("wrote %s: the %s decoded, %.2f MB\n", out.c_str(), what, bytes / 1e6);
      return;
    }
    if (!fit.empty()) {
      compress::CorrectionOptions o;
      o.grid = grid;
      o.ndf_side = ndf_side;
      o.progress = true;
      const compress::CorrectedFitStats st = compress::write_corrected_fit(in, fit, out, o);
      std::printf("wrote %s: %s (%.1f kB) through %s's %zu incidences, luminance correction %u x %u each; %.1f kB, "
                  "%.1fx smaller than %s; luminance off by %.3f (ln, RMS over nodes) before the correction, %.3f after; "
                  "%.1f s\n",
                  out.c_str(), fit.c_str(), st.fit_bytes / 1e3, in.c_str(), st.incidences, st.grid, st.grid,
                  st.bytes / 1e3, double(std::filesystem::file_size(in)) / double(st.bytes), in.c_str(),
                  st.log_rms_before, st.log_rms_after, st.seconds);
      return;
    }
    SpectralPackOptions o;
    o.rank = rank;
    o.cie_norm = norm == "cie";
    const SpectralPackStats st = pack_rgl_file(in, out, o);
    std::printf("wrote %s: rank %d of %zu bands (%s norm), %.1f kB, %.1fx smaller than %s; spectra rows off "
                "by %.4f RMS (p99 %.4f, relative, every band alike); vndf %s\n",
                out.c_str(), st.rank, st.bands, norm.c_str(), st.bytes / 1e3,
                double(std::filesystem::file_size(in)) / double(st.bytes), in.c_str(), st.row_rel_rms, st.row_rel_p99,
                st.vndf_stored ? "stored (the file's is not the one its ndf and sigma give)" : "recomputed from ndf and sigma");
  });
}

}  // namespace facet::app
