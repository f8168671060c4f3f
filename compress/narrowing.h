// The lobes' narrowing toward grazing (issue 20): a width factor W(θd) per θd node of the fit
// grid, by which the factored model's D is looked up in slope space,
//   D(θh, φh; θd) = D_table(θh', φh),  tan θh' = tan θh / W(θd),
// so that one lobe's table holds a peak whose width changes with θd. Measured glossy paints and
// plastics, and the `glossy` stand-in, narrow from a half-width of 1.6–2.5° at normal incidence
// to 0.4–0.9° near grazing (their surface looks smoother at grazing: the phase roughness σ·cos θ
// of Beckmann–Kirchhoff and Harvey–Shack scattering), which one D(θh)·F(θd) cannot follow; for
// a GGX lobe whose roughness is α(θd) the slope scaling is exact up to cos⁴θh'/cos⁴θh, with F
// taking the peak's growth 1/W². W is measured from the input before the fit: at each θd node,
// the half width at half maximum in θh of the band-summed data above their floor (averaged over
// a few φh and φd), relative to the first θd node's, as tan(hw)/tan(hw₀).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "compress/grid.h"

namespace facet::compress {

struct NarrowingEstimate {
  std::vector<float> w;          ///< per θd node (empty: no narrowing worth a table)
  std::vector<float> half_width; ///< the measured half width per θd node (rad; 0 where none)
  int measured_rows = 0;         ///< θd nodes whose peak could be measured
};

/// W from the input on `grid`'s θd nodes (grid.narrowing ignored). `lambdas`: the wavelengths to
/// evaluate (empty: the input's own bands, all of them). Rows where the data show no peak (its
/// top under kPeakContrast times its floor, or no half-maximum crossing before the horizon)
/// take their nearest measured neighbour's W. W is left empty when fewer than 3 rows were
/// measured or when it stays within kNarrowingNoise of 1 everywhere.
NarrowingEstimate estimate_narrowing(const Brdf& brdf, std::span<const float> lambdas, const GridSpec& grid);

/// A peak's top over its floor below which its width is not measured.
constexpr double kPeakContrast = 4.0;
/// |W − 1| below which everywhere the table is dropped (the half width's own resolution on the
/// estimator's θh samples is a few per cent).
constexpr double kNarrowingNoise = 0.1;

}  // namespace facet::compress
