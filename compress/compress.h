// The compression layer's entry points for the layers above (renderer, app): fit a measured
// file into the factored model (or reuse a cached fit), and load compressed .fbrdf files.
// PLACEHOLDER until issue 3 lands: the real header keeps these declarations.
#pragma once

#include <string>

#include "brdf/brdf.h"

namespace facet::compress {

struct CompressOptions {
  std::string preset = "default";  ///< "paper" or "default" (see compress/ presets)
  float lambda_min = 0.f;          ///< sensor range (nm): bands outside it, but the nearest
  float lambda_max = 1e30f;        ///<   neighbour on each side, are not loaded or fitted
  std::string cache_dir;           ///< where fits are cached by content hash; empty: no cache
  int threads = 0;                 ///< 0: all cores
  bool progress = true;
};

/// The factored model of a measured file (.bsdf or .binary), fitted now or taken from the cache.
BrdfPtr compressed_from_file(const std::string& measured_path, const CompressOptions& options);
/// Load a compressed file written by `facet fit`.
BrdfPtr load_fbrdf(const std::string& path);
/// Multi-line summary of an .fbrdf file for `facet info`.
std::string describe_fbrdf(const std::string& path);
/// True if the file starts with the .fbrdf magic.
bool is_fbrdf(const std::string& path);

}  // namespace facet::compress
