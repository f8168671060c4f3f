// Which of a spectral input's bands to fit (ours): an RGL file holds 195 bands, 3.3 nm apart,
// far finer than most materials' spectra change, and the factored model is evaluated at any
// wavelength by linear interpolation between the bands it holds (factored_model.h). So a fit
// need only hold the bands between which the data themselves interpolate linearly to within a
// small error: the fewest bands, the first and the last always among them, such that every
// band left out is reproduced by the linear interpolation of the two kept around it, on the
// fit grid's samples, within `tol` in the validation's log metric (metrics.h: RMS over the valid
// samples of ln(1 + f̂·cos θi) − ln(1 + f·cos θi)). The fit then costs and stores that many bands,
// and is measured at every band of the input (compress.cpp; an input with bands of its own, a
// measured file: an analytic model is fitted at the wavelengths asked for).
#pragma once

#include <cstddef>
#include <vector>

#include "compress/resample.h"

namespace facet::compress {

/// The bands to keep (indices, increasing; all of them for fewer than 3 bands, RGB data, or
/// tol ≤ 0): greedily from the first, each kept band the farthest from the last one kept at
/// which every band between them interpolates within tol.
std::vector<size_t> select_fit_bands(const Resampled& data, double tol);
/// The error of band c interpolated linearly in wavelength between bands a < c < b: RMS over the
/// samples valid in all three of ln(1 + f̂·cos θi) − ln(1 + f·cos θi).
double interpolation_error(const Resampled& data, size_t a, size_t c, size_t b);
/// `data` with only the bands `keep` (indices, increasing): pass it moved where it is not needed
/// whole after (the samples then move with it).
Resampled band_subset(Resampled data, const std::vector<size_t>& keep);

}  // namespace facet::compress
