// Merging renders of disjoint sample ranges of one scene into one render (DESIGN.md "Scale":
// a large render split into independent jobs with one seed — `facet render --first-sample` —
// whose results are merged at the end by `facet merge`). A sample's random numbers depend
// only on (seed, pixel, sample index), so the parts are the samples of one render: the merged
// mean is the spp-weighted mean of the parts' means, and the merged per-sample variance is
// the exact pooled variance of Chan, Golub & LeVeque (1979, "Updating formulae and a
// pairwise algorithm for computing sample variances"): with M2 = (n − 1)·s² of each part,
//   n = n_a + n_b,  δ = mean_b − mean_a,  mean = mean_a + δ·n_b/n,
//   M2 = M2_a + M2_b + δ²·n_a·n_b/n,
// applied part by part in double, so only one part's pixels are in memory at a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/image/render_files.h"

namespace facet::render {

/// Count, mean and M2 = Σ (x − mean)² of a sample.
struct Moments {
  double n = 0, mean = 0, m2 = 0;
};
/// The moments of the union of two disjoint samples (Chan et al.'s pairwise formula).
inline Moments pool(const Moments& a, const Moments& b) {
  double n = a.n + b.n;
  if (n == 0) return {};
  double d = b.mean - a.mean;
  return {n, a.mean + d * (b.n / n), a.m2 + b.m2 + d * d * (a.n * b.n / n)};
}

/// A part's EXR header, checked: the keys a merge needs are there and well formed, the
/// variance layer is there, and the sample ranges hold facet:spp samples.
struct RenderPart {
  std::string path;
  int width = 0, height = 0;
  int64_t spp = 0;
  std::vector<SampleRange> ranges;
  ImageMetadata meta;
  bool has_luminance_variance = false;  ///< variance.Y is there (files since it existed)
};
/// Throws facet::Error naming the path and the key (missing file, not a facet render, ...).
RenderPart read_render_part(const std::string& path);

/// Check that the parts are of one render — the same resolution, facet:scene, facet:seed,
/// facet:lambda_range_nm, facet:materials and facet:exposure as the first — and that their
/// sample ranges are disjoint; throws facet::Error naming the file(s) and the key.
void check_render_parts(const std::vector<RenderPart>& parts);

struct MergedRender {
  Image mean, variance;  ///< as RenderResult::image and ::variance
  Image luminance_variance;  ///< as RenderResult::luminance_variance; empty unless every part has it
  ImageMetadata meta;    ///< the shared keys; spp, first sample, ranges, NaN, time, rays summed
  float exposure = 0.f;
  int64_t spp = 0;
  uint64_t nan_samples = 0;
  std::vector<SampleRange> ranges;
  std::vector<std::string> parts;  ///< the files merged (an output may not overwrite one)
};

/// Read and check every part's header, then pool their pixels one part at a time (in order of
/// first sample, so the result does not depend on the order given). Throws facet::Error
/// naming the file on any bad input (also a NaN, Inf or negative variance in its pixels).
MergedRender merge_render_files(const std::vector<std::string>& paths);

/// STEM.exr + STEM.png, as a render writes them (write_render_files).
void write_merged_render(const MergedRender& merged, const std::string& stem);

}  // namespace facet::render
