// Whether the input has the half-turn symmetry the presets' tables assume: fr(R·wi, R·wo) =
// fr(wi, wo) for R the rotation by π about the normal. With it, D's azimuth (φh) and G's
// azimuth need cover only half the circle (period π); without it (a tilted or sheared
// surface, a blazed finish, an RGL file of reduction 1 that shows no such symmetry) folding
// them would average a lobe with its half-turn image. Taken from the data, not assumed: the
// input is evaluated on pairs — half uniform over the hemisphere, half from its own sampler,
// so its peaks are asked — and at their half-turn images; the asymmetry is the relative RMS
// difference of the cosine-weighted values, band-averaged:
//   a = sqrt(Σ c² (f(R wi, R wo) − f(wi, wo))² / Σ c² ((f(R wi, R wo) + f(wi, wo)) / 2)²),
//   c = cos θi cos θo.
// A symmetric input reads its evaluation's own noise: 0 for analytic models, isotropic data
// and RGL files of reduction 2 or 4 (mirrored by construction), the interpolation's asymmetry
// for an RGL file of reduction 1 whose φi samples a half turn maps onto each other (0 to float
// rounding). kHalfTurnTolerance (2 %) sits well above that and well below what a real
// asymmetry gives (a GGX lobe tilted by 15° reads ≈ 0.5).
#pragma once

#include <cstdint>
#include <span>

#include "brdf/brdf.h"
#include "compress/grid.h"

namespace facet::compress {

constexpr double kHalfTurnTolerance = 0.02;

struct HalfTurnSymmetry {
  double asymmetry = 0;   ///< a above (0: exactly symmetric on the pairs)
  int pairs = 0;          ///< pairs with a non-zero value
  bool symmetric() const { return asymmetry <= kHalfTurnTolerance; }
};

/// Measure the half-turn symmetry of `brdf` at the given wavelengths (its own bands when
/// they are exactly these), on `pairs` pairs with a fixed seed.
HalfTurnSymmetry measure_half_turn_symmetry(const Brdf& brdf, std::span<const float> wavelengths, int pairs = 4096,
                                            uint64_t seed = 20261221);

/// The grid with D's and G's azimuths over the whole circle [0, 2π), at twice their nodes (the
/// same resolution as over the half circle); F's φd axis keeps its period π (reciprocity).
GridSpec full_circle(const GridSpec& grid);

}  // namespace facet::compress
