// The files of a render, as `facet render` writes them and `facet merge` reads them back:
//   STEM.exr  float, two layers — R, G, B: the mean over the samples (linear sRGB) and
//             variance.R, variance.G, variance.B, variance.Y: the per-sample variance of one
//             sample's RGB and of its luminance Y (divide by spp for the mean's; Y's includes
//             the channels' covariances, which the noise-corrected comparison needs) — and
//             facet:* metadata (see below);
//   STEM.png  8-bit sRGB of the mean at the film's exposure.
// The mean, the variance and the sample count of every pixel are what an exact merge of
// renders of disjoint sample ranges needs (Chan, Golub & LeVeque 1979, see render_merge.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/image/image.h"

namespace facet::render {

/// Metadata keys of a render's EXR (values are strings):
///   facet:spp            samples per pixel
///   facet:first_sample   the first sample index traced
///   facet:sample_ranges  every sample index range traced, half-open, "0-8" or "0-8,16-24"
///                        (a merge of non-adjacent ranges has several)
///   facet:seed, facet:scene (absolute path), facet:lambda_range_nm ("360-830"),
///   facet:materials, facet:exposure (PNG stops): what every part of one render shares
///   facet:nan_samples    NaN/Inf samples dropped (counted as zero)
///   facet:time_s, facet:rays, facet:rays_per_s, facet:threads
///   facet:merged_parts   (merges only) how many render files went into it
inline constexpr const char* kVarianceLayer = "variance";

/// Sample index range [begin, end).
struct SampleRange {
  int64_t begin = 0, end = 0;
  bool operator==(const SampleRange&) const = default;
};

/// "0-8,16-24": sorted, adjacent or touching ranges joined.
std::string format_sample_ranges(std::vector<SampleRange> ranges);
/// The inverse; throws facet::Error naming `where` on anything else (or an empty range).
std::vector<SampleRange> parse_sample_ranges(const std::string& text, const std::string& where);

/// A number for metadata with 9 significant digits: a float read back is the same float.
std::string exact_number_text(double x);

/// The stem of a render's outputs: `path` without a trailing .exr or .png ("-o out/x.exr"
/// names out/x.exr and out/x.png, not out/x.exr.exr).
std::string render_stem(const std::string& path);

/// Throws facet::Error naming `what` and the path unless STEM.exr and STEM.png can be written
/// (neither is a folder; the folder exists or can be created, and is writable): the check a
/// render makes before it starts.
void check_render_outputs(const std::string& stem, const std::string& what);

/// Write STEM.exr (mean + variance layers, metadata) and STEM.png (sRGB at `exposure`
/// stops); folders are created. `luminance_variance` (1 channel) may be empty: the file then
/// has no variance.Y. Both are written to temporaries first and renamed into place
/// only when both were written, so a failure leaves an existing STEM.exr and STEM.png as they
/// were. `inputs` (e.g. the parts of a merge) may not be overwritten.
void write_render_files(const std::string& stem, const Image& mean, const Image& variance,
                        const Image& luminance_variance, const ImageMetadata& meta, float exposure, const std::vector<std::string>& inputs = {});

/// A render's EXR read back: both layers and the metadata.
struct RenderFile {
  std::string path;
  Image mean, variance;
  Image luminance_variance;  ///< variance.Y; empty (width 0) in files written before it existed
  ImageMetadata meta;
};
/// Throws facet::Error naming the path (missing file, not an image, no variance layer).
RenderFile read_render_file(const std::string& path);

}  // namespace facet::render
