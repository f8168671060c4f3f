// The files of a render, as `facet render` writes them and `facet merge` reads them back:
//   STEM.exr  float, two layers — R, G, B: the mean over the samples (linear sRGB) and
//             variance.R, variance.G, variance.B, variance.Y: the per-sample variance of one
//             sample's RGB and of its luminance Y (divide by spp for the mean's; Y's includes
//             the channels' covariances, which the noise-corrected comparison needs) — and
//             facet:* metadata (see below);
//   STEM.png  8-bit sRGB of the mean at the film's exposure.
// The two change together: a write killed at any point leaves the previous pair or the new one
// as every reader here sees it. They are written to temporaries, then a journal
// (.STEM.pair-journal, the commit point) names them, then they are renamed into place and the
// journal removed; a journal left by a killed write is completed by the next write of the
// pair and by every reader (read_render_file, read_render_part, facet compare) before it reads
// (output_files.h says why two loose files need a journal). A viewer that opens STEM.png
// itself in the moment between a kill after the commit point and the next facet command may
// see the new PNG beside the old EXR, or the other way round; the journal says so.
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
/// has no variance.Y. Both are written to temporaries first and renamed into place through
/// the pair's journal only when both were written (see the top), so a failure or a kill
/// leaves an existing STEM.exr and STEM.png as they were or both new. `inputs` (e.g. the parts
/// of a merge) may not be overwritten.
void write_render_files(const std::string& stem, const Image& mean, const Image& variance,
                        const Image& luminance_variance, const ImageMetadata& meta, float exposure, const std::vector<std::string>& inputs = {});

/// The journal of the pair STEM.exr + STEM.png (`path`: the stem or either file).
std::string render_journal(const std::string& path);
/// Complete a write of the pair that was killed after its commit point (finish_journal);
/// returns whether there was one. Readers of a render file call it first.
bool finish_render_write(const std::string& path);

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
