// The heatmap colour ramp and the mapping from relative error to a position on it.
// Ramp: matplotlib's "viridis" (perceptually uniform, ordered in lightness, readable in grey
// and by colour-blind viewers), sampled at 33 of its 256 entries; see colormap.cpp.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace facet::analysis {

using Rgb = std::array<float, 3>;

/// Viridis at t in [0, 1] (clamped; NaN maps to 0), display-space sRGB in [0, 1].
Rgb viridis(double t);
/// The ramp's control points as (t, rgb) pairs, for plotting tools that take a palette.
const std::vector<std::pair<double, Rgb>>& viridis_knots();

/// How relative errors map onto the ramp: linear on [lo, hi], or logarithmic on [lo, hi]
/// (lo > 0). Values outside the range are clamped to its ends.
struct HeatmapScale {
  bool log = false;
  double lo = 0.0, hi = 0.2;  // relative error as a fraction (0.2 = 20 %)
  std::string rule;           // how the range was chosen, for captions and reports

  /// Position on the ramp in [0, 1].
  double to_unit(double error) const;
  /// Colour-bar tick values (relative error as a fraction), ascending, both ends included:
  /// linear: multiples of a round step; log: 1, 2, 5 × 10^k inside the range.
  std::vector<double> ticks() const;
};

/// Smallest of {1, 1.5, 2, 2.5, 3, 4, 5, 6, 8} × 10^k that is ≥ v (v > 0): a round top for
/// the colour bar that wastes at most a third of its range.
double nice_ceil(double v);
/// Fixed linear range [0, max_error]. Throws facet::Error unless max_error > 0.
HeatmapScale linear_scale(double max_error);
/// Logarithmic range [max_error / 10^decades, max_error]. Throws unless both are > 0.
HeatmapScale log_scale(double max_error, double decades);
/// The top of the range from the 99th percentile of the errors, rounded up by nice_ceil
/// (1 % when the 99th percentile is 0), linear from 0 or logarithmic over `decades`.
HeatmapScale auto_scale(double p99, bool log, double decades = 2.0);

}  // namespace facet::analysis
