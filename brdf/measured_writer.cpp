// Virtual acquisition into RGL .bsdf or MERL .binary files (see measured_writer.h).
#include "brdf/measured_writer.h"

#include <chrono>
#include <filesystem>

#include "brdf/merl/merl_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/util/error.h"

namespace facet {

bool is_merl_output(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".binary") return true;
  if (ext == ".bsdf") return false;
  fail(path, ": unknown output format '", ext, "' (expected .bsdf, an RGL file, or .binary, a MERL file)");
}

MeasuredWriteResult write_measured(const Brdf& model, const MeasuredOutput& out, const MeasuredWriteOptions& o) {
  const std::string& path = out.path;
  MeasuredWriteResult r;
  r.merl = out.merl;
  const auto t0 = std::chrono::steady_clock::now();
  if (r.merl) {
    write_merl_from_model(model, path, o.merl_max_theta, o.merl_channels == MerlChannels::Colour);
    r.layout = str("MERL isotropic RGB ", MerlBrdf::kThetaH, " x ", MerlBrdf::kThetaD, " x ", MerlBrdf::kPhiD);
  } else {
    if (o.merl_max_theta < 90.f) fail(path, ": a MERL no-data angle (--merl-max-theta) goes with a .binary output");
    AcquisitionSettings s = acquisition_preset(o.preset, o.rgb, o.isotropic);
    s.reduction = o.isotropic ? 1 : o.reduction;
    if (!o.rgb && !o.wavelengths.empty()) s.wavelengths = o.wavelengths;
    s.description = o.description;
    s.progress = o.progress;
    RglTables t = acquire_rgl(model, s);
    write_rgl_file(path, t);
    r.layout = str(o.rgb ? "RGB " : "spectral ", o.isotropic ? "isotropic" : "anisotropic", ", ", t.n_phi(),
                   " phi_i x ", t.n_theta(), " theta_i, ", t.n_bands(), o.rgb ? " channels" : " bands");
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.bytes = std::filesystem::file_size(path);
  return r;
}

MeasuredWriteOptions export_options(const Brdf& material, const std::string& source, const MeasuredOutput& out,
                                    const std::string& preset) {
  MeasuredWriteOptions o;
  o.preset = preset;
  o.rgb = material.band_kind() == BandKind::Rgb;
  o.isotropic = material.isotropic();
  o.merl_channels = MerlChannels::Colour;
  const auto bands = material.bands();
  if (!o.rgb) {
    if (bands.empty()) fail(source, ": the material has no bands of its own to export");
    o.wavelengths.assign(bands.begin(), bands.end());
  }
  if (out.merl && !o.isotropic)
    fail(source, ": an anisotropic material cannot be written as MERL (", out.path,
         "): a MERL file holds isotropic data only (θh, θd, φd, no azimuth of the half vector); "
         "export it as an RGL .bsdf instead");
  o.description = str("facet export of ", std::filesystem::path(source).filename().string(), " (",
                      material.describe(), ")");
  return o;
}

MeasuredWriteResult measure_model(const std::string& caller, const std::string& model,
                                  const std::vector<std::string>& params, const std::string& params_option,
                                  const MeasuredOutput& out, MeasuredWriteOptions o) {
  if (!(o.merl_max_theta >= 1.f && o.merl_max_theta <= 90.f))
    fail(out.path, ": a MERL no-data angle (merl max theta) of ", o.merl_max_theta, " degrees; expected 1 to 90");
  BrdfPtr brdf = make_model(model, ModelParams::parse(params, params_option));
  std::string param_text;
  for (const auto& p : params) param_text += " --param " + p;
  o.description = str(caller, " --model ", model, param_text, " --preset ", o.preset, o.rgb ? " --rgb" : "",
                      o.isotropic ? " --isotropic" : "",
                      !o.isotropic && o.reduction != 1 ? str(" --reduction ", o.reduction) : "",
                      o.merl_max_theta < 90.f ? str(" --merl-max-theta ", o.merl_max_theta) : "", " (",
                      brdf->describe(), ")");
  return write_measured(*brdf, out, o);
}

}  // namespace facet
