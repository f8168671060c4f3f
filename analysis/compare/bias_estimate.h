// The compression error apart from the Monte-Carlo noise: the systematic difference (bias)
// between two independent renders A (reference: the measured material) and B (e.g. the
// compressed one), estimated from the per-pixel sample variances the renders carry
// (render_files.h: variance.Y), with an uncertainty.
//
// For pixel i with mean luminances A_i, B_i over n_A, n_B independent samples and per-sample
// luminance variances s²_A,i, s²_B,i, the difference d_i = B_i − A_i satisfies
//   E[d_i²] = b_i² + σ²_A,i/n_A + σ²_B,i/n_B,     b_i = E[B_i] − E[A_i] (the bias),
// and the sample variances are unbiased for σ², so q_i = d_i² − s²_A,i/n_A − s²_B,i/n_B is an
// unbiased estimate of b_i². Relative to the reference, z_i = q_i / r_i² with
//   r_i = max(mean of A over the object pixels among pixel i's 8 neighbours, floor):
// a normalisation that does not use pixel i's own samples (neighbouring pixels trace
// independent samples), so E[z_i] = b_i² · E[1/r_i²] stays unbiased — with r_i = A_i itself,
// the noise of A_i in both numerator and denominator leaves a positive bias of order
// 6 (σ_A/A)⁴ that does not average out over pixels. A pixel with no object neighbour uses
// A_i (counted in `isolated`).
//
// Over a set S of N pixels: the mean squared relative bias M = mean_S z_i, its standard
// error sd_S(z)/√N (pixels are independent samples; this includes the spread of the bias
// over the set, so it is conservative for the set itself), and
//   relative RMS compression error = √max(M, 0), with the interval √max(M ∓ 2·se, 0) (≈ 95 %).
// The RMS bounds the mean relative error from above. Beside it: the observed relative RMS
// difference √mean(d²/r²) and the part the noise explains, √mean((s²_A/n_A + s²_B/n_B)/r²).
//
// Per-pixel maps (for the heatmap): z and the noise term averaged over a (2k+1)² window of
// object pixels, then the square root: the compression error where it exceeds the noise, and
// the noise floor it is measured against.
//
// The renders must be independent: two renders with one seed and overlapping sample ranges
// (e.g. `facet run`'s reference and compressed images, rendered with common random numbers)
// share their noise, and E[d²] then lacks the covariance term; independent_renders() says
// whether metadata show that.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/image/image.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

/// One render as the estimate needs it: the mean image (RGB), its per-sample RGB variance and
/// luminance variance (may be null or empty: then a bound from the RGB variances, which takes
/// the channels as fully correlated — the noise is over-, the bias underestimated; see
/// NoisyLuminance::exact_variance), and the samples per pixel.
struct NoisyRender {
  std::string name;
  const Image* mean = nullptr;
  const Image* variance = nullptr;
  const Image* luminance_variance = nullptr;
  int64_t spp = 0;
};

/// Per-pixel luminance and the variance of that mean (per-sample variance / spp).
struct NoisyLuminance {
  std::string name;
  int width = 0, height = 0;
  std::vector<double> mean, variance_of_mean;
  bool exact_variance = true;  ///< from variance.Y (else the full-correlation bound)
  bool variance_known = true;  ///< spp ≥ 2 (one sample has no sample variance: the noise is unknown)
};
/// Throws facet::Error naming the render on a size mismatch, a NaN, a negative variance, spp < 1.
NoisyLuminance noisy_luminance(const NoisyRender& render);

/// The estimate over one set of pixels (fractions, relative to the reference).
struct BiasStats {
  size_t count = 0;
  double bias_ms = 0, bias_ms_se = 0;  ///< M and its standard error
  double observed_ms = 0;              ///< mean d²/r²
  double noise_ms = 0;                 ///< mean (s²_A/n_A + s²_B/n_B)/r²
  double noise_ms_reference = 0, noise_ms_other = 0;  ///< each render's part of it
  double bias_rms() const;             ///< √max(M, 0)
  double bias_rms_lo() const;          ///< √max(M − 2 se, 0)
  double bias_rms_hi() const;          ///< √max(M + 2 se, 0)
  double observed_rms() const;
  double noise_rms() const;
  /// M − 2 se > 0: a bias the noise cannot explain.
  bool significant() const { return bias_ms - 2.0 * bias_ms_se > 0.0; }
};

struct BiasResult {
  std::string reference_name, other_name;
  int width = 0, height = 0;
  double floor = 0;
  bool exact_variance = true;  ///< both renders carried variance.Y
  bool noise_known = true;     ///< both renders have spp ≥ 2; else only the observed figures mean anything
  size_t isolated = 0;         ///< object pixels without an object neighbour
  BiasStats all;
  std::optional<BiasStats> near_grazing, rest;
  int map_radius = 2;
  std::vector<float> bias_map, noise_map;  ///< per pixel (0 outside the mask), relative
  std::vector<uint8_t> mask;
};

/// The estimate for `other` against `reference` over the object pixels (`mask`, one entry per
/// pixel, required) and, if `grazing` is non-empty, split into near grazing and the rest.
/// `floor`: the absolute luminance floor of the normalisation (as CompareResult::floor).
/// Throws facet::Error naming the renders on a size mismatch or an empty mask.
BiasResult estimate_bias(const NoisyLuminance& reference, const NoisyLuminance& other,
                         const std::vector<uint8_t>& mask, const std::vector<uint8_t>& grazing,
                         double floor, int map_radius = 2);

/// The 99th percentile, over the object pixels, of the larger of the two maps: the top of a
/// colour scale that shows both (compression error and noise floor) alike.
double bias_maps_p99(const BiasResult& r);

/// Whether two renders' metadata (facet:seed, facet:sample_ranges, facet:scene_hash) show
/// independent samples: different seeds, or one seed with disjoint sample ranges. Renders
/// without that metadata are taken as independent with a note in `why`.
bool independent_renders(const ImageMetadata& a, const ImageMetadata& b, std::string* why);

}  // namespace facet::analysis
