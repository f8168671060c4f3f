// Write any facet BRDF as a measured file other renderers read, by virtual acquisition: an RGL
// .bsdf (Dupuy & Jakob 2018, the layout of REFERENCES.md §1, readable by pbrt-v4's `measured`
// material and Mitsuba 3's `measured` plugin; brdf/rgl/acquisition.h) or a MERL .binary
// (Matusik et al. 2003, isotropic RGB; brdf/merl/merl_brdf.h). One entry for `facet measure`
// (an analytic model, the acquisition's own settings; measure_model, shared with Python's
// facet.measure) and `facet export` (a material file written in its own terms: spectral at its
// own bands or RGB, isotropic where it is).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "brdf/brdf.h"

namespace facet {

/// How a spectral model gives the three channels of a MERL file.
enum class MerlChannels {
  PointSample,  ///< fr at the nominal channel wavelengths (fast; `facet measure`'s test inputs)
  Colour,       ///< the linear-sRGB colour of its spectrum under D65 (rgb_from_spectrum; export)
};

struct MeasuredWriteOptions {
  std::string preset = "database";  ///< RGL: the acquisition grid, "database" or "small"
  bool rgb = false;                 ///< RGL: RGB channels instead of spectra
  bool isotropic = false;           ///< RGL: one φi
  int reduction = 1;                ///< RGL anisotropic: φi over 2π/reduction (1, 2, 4)
  /// RGL spectral: the bands to write; empty: the preset's (195 over 360–1000 nm, or 8).
  std::vector<float> wavelengths;
  float merl_max_theta = 90.f;      ///< MERL: cells with θi or θo beyond this are no-data
  MerlChannels merl_channels = MerlChannels::PointSample;
  std::string description;          ///< RGL: the file's description field
  bool progress = true;
};

/// What was written, for the command's one-line summary.
struct MeasuredWriteResult {
  bool merl = false;
  uint64_t bytes = 0;
  double seconds = 0;
  std::string layout;  ///< "spectral anisotropic, 16 phi_i x 8 theta_i, 195 bands" or the MERL grid
};

/// The format from the output's extension (.bsdf or .binary); anything else throws naming it.
bool is_merl_output(const std::string& path);

/// An output path with its format, told by its extension once (is_merl_output: an unknown one
/// throws naming the path), before any work; then handed to export_options and write_measured.
struct MeasuredOutput {
  std::string path;
  bool merl;
  MeasuredOutput(std::string p) : path(std::move(p)), merl(is_merl_output(path)) {}  // NOLINT: implicit
  MeasuredOutput(const char* p) : MeasuredOutput(std::string(p)) {}                   // NOLINT: implicit
};

/// Measure `model` and write it atomically to `out` (.bsdf or .binary).
MeasuredWriteResult write_measured(const Brdf& model, const MeasuredOutput& out, const MeasuredWriteOptions& options);
/// The options that write a material file in its own terms: spectral at its bands (RGB for RGB
/// data), isotropic where the material is (Brdf::isotropic), reduction 1, MERL channels as
/// colours. Writing an anisotropic material as MERL throws, naming `source` and why.
MeasuredWriteOptions export_options(const Brdf& material, const std::string& source, const MeasuredOutput& out,
                                    const std::string& preset);
/// `facet measure` and Python's facet.measure: the analytic model `model` made from `params`
/// ("key=value"; an error names `params_option`), measured with `options` (its description
/// set here: `caller` and the settings that give the file, then the model's own description)
/// and written to `out`. An unknown output format is refused before the model is made.
MeasuredWriteResult measure_model(const std::string& caller, const std::string& model,
                                  const std::vector<std::string>& params, const std::string& params_option,
                                  const MeasuredOutput& out, MeasuredWriteOptions options);

}  // namespace facet
