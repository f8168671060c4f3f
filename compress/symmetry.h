// The input's symmetries about the normal, taken from the data, not assumed: isotropy (fr
// unchanged by any rotation R_α of both directions about the normal) and the half-turn
// symmetry (R_π alone), which the presets' tables assume. Isotropic input needs no azimuth in
// D or G at all (one φh node, G of elevation: the lobes cost a 48th of their bytes); input
// with the half-turn symmetry needs D's and G's azimuths over half the circle (period π);
// input without it (a tilted or sheared surface, a blazed finish) over the whole circle, where
// folding would average a lobe with its half-turn image. Measured on pairs — half uniform over
// the hemisphere, half from the input's own sampler, so its peaks are asked — and at their
// rotated images; the asymmetry is the mean over pairs of the band-summed relative difference,
//   a = mean_p Σ_b |f_b(R wi, R wo) − f_b(wi, wo)| / Σ_b (f_b(R wi, R wo) + f_b(wi, wo)) / 2,
// each pair in [0, 2], R = R_π (half turn) or R_α with α uniform per pair (isotropy). Per
// pair, so that no pair dominates: a summed squared difference was ruled by the float
// rounding of a few grazing pairs whose values are 10⁴–10⁶ on a 0.01-rad-wide peak (the
// isotropic glossy stand-in read 0.05 that way, 3e-5 this way).
// Tolerances, from what symmetric inputs read:
//  - isotropy, kIsotropyTolerance = 2 %: analytic isotropic models (plastic 3e-7, glossy 3e-5),
//    MERL files and isotropic RGL files (0: their tables hold no azimuth); anisotropic
//    materials read far above (the Morpho file 0.73, GGX αx = 0.05, αy = 0.3: 1.2);
//  - half turn, kHalfTurnTolerance = 25 %: an RGL file of reduction 1 interpolates between its
//    φi slices, and where a half turn maps no slice onto a slice that interpolation is not
//    symmetric even when the material is: the main job's Morpho file (16 φi over 2π, the
//    analytic material exactly symmetric) reads 0.18. Fitted over the whole circle anyway, its
//    image error rose from 7.6 % to 8.4 % (noise removed; 1.6× the bytes): an asymmetry at the
//    level of the file's own interpolation is not worth the bytes. A real asymmetry reads far
//    above: the tilted_conductor stand-in (15°) 1.23.
#pragma once

#include <cstdint>
#include <span>

#include "brdf/brdf.h"
#include "compress/grid.h"

namespace facet::compress {

constexpr double kIsotropyTolerance = 0.02;
constexpr double kHalfTurnTolerance = 0.25;

struct Symmetry {
  double rotation = 0;    ///< asymmetry under rotations R_α (0: isotropic on the pairs)
  double half_turn = 0;   ///< asymmetry under the half turn R_π
  int pairs = 0;          ///< pairs with a non-zero value
  bool isotropic() const { return rotation <= kIsotropyTolerance; }
  bool half_turn_symmetric() const { return half_turn <= kHalfTurnTolerance; }
};

/// Measure the symmetries of `brdf` at the given wavelengths (its own bands when they are
/// exactly these), on `pairs` pairs with a fixed seed.
Symmetry measure_symmetry(const Brdf& brdf, std::span<const float> wavelengths, int pairs = 4096,
                          uint64_t seed = 20261221);

/// The grid for isotropic data: one φh node and G of elevation (F's φd axis as it is).
GridSpec isotropic_grid(const GridSpec& grid);

/// The grid with D's and G's azimuths over the whole circle [0, 2π), at twice their nodes (the
/// same resolution as over the half circle); F's φd axis keeps its period π (reciprocity).
GridSpec full_circle(const GridSpec& grid);

}  // namespace facet::compress
