// Measured BRDF files: detect the format from the file's first bytes and load or describe it.
// Formats: RGL tensor files (.bsdf, Dupuy & Jakob 2018) and MERL .binary (Matusik et al. 2003).
#pragma once

#include <string>

#include "brdf/brdf.h"

namespace facet {

/// What to keep of a file when loading it.
struct LoadOptions {
  /// Wavelength range (nm) the caller needs. Only the bands inside it, plus the nearest band
  /// outside on each side (so that interpolation across the ends stays exact), are held in
  /// memory. The default keeps every band. RGB files ignore it.
  float lambda_min = 0.f;
  float lambda_max = 1e30f;
};

enum class MeasuredFormat { Rgl, Merl, Unknown };

/// Format from the magic bytes (RGL: "tensor_file\0"; MERL: three int32 dimensions each in
/// 1..4096, whatever the file's size: load_merl says if the size does not match). Throws if the
/// file cannot be opened.
MeasuredFormat detect_measured_format(const std::string& path);

/// Load a measured file of either format; errors name the file and what was wrong.
BrdfPtr load_measured(const std::string& path, const LoadOptions& options = {});

/// The bytes of a measured file that hold the data of `kept` of its bands, for a like-for-like
/// compression ratio: the whole file less the spectra (and wavelength entries) of the bands not
/// kept. RGL spectral files: `kept` is the number of wavelengths loaded or fitted; RGB and MERL
/// files hold their three channels in every sample, so a fit of all three counts the whole file.
uint64_t measured_bytes(const std::string& path, size_t kept);

/// Multi-line human-readable summary for `facet info`: format, isotropy, incidences, bands,
/// table sizes, file size, description.
std::string describe_measured(const std::string& path);

}  // namespace facet
