// Resampling of any facet BRDF on the Rusinkiewicz fit grid (METHOD.md "Pipeline" step 1):
// the geometry of every grid node (directions, G interpolation, cosines, volume form) is
// computed once and shared by all bands; the values of all bands are evaluated at once per
// node (eval_bands, or eval at chosen wavelengths for analytic models without bands), on all
// cores. Nodes below the horizon or grazing or where the data hold no measurement (MERL's
// no-data cells), and values that are NaN, infinite, negative or absurdly large, are masked
// (never fitted), with counts of each reason.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "compress/grid.h"

namespace facet::compress {

/// cos θ below which a direction counts as grazing and its node is masked (θ > 89.43°): the
/// model's 1/(cos θi cos θo) is stiff there and measured data are unreliable.
constexpr float kGrazingCos = 0.01f;
/// Values above this are masked as "huge" (no physical BRDF sample on a fit grid is this large;
/// an α = 0.001 GGX peak is ~1e5).
constexpr float kHugeValue = 1e10f;

struct MaskCounts {
  uint64_t below_horizon = 0;  ///< wi or wo under the surface (per node, all bands)
  uint64_t grazing = 0;        ///< cos θi or cos θo < kGrazingCos (per node, all bands)
  uint64_t no_data = 0;        ///< the data hold no measurement there (Brdf::has_data; per node)
  uint64_t nan = 0, inf = 0, negative = 0, huge = 0;  ///< per value
  uint64_t total() const { return below_horizon + grazing + no_data + nan + inf + negative + huge; }
  MaskCounts& operator+=(const MaskCounts& o);
};

/// The nodes of the grid kept for fitting (above the horizon, not grazing), in ascending flat
/// grid index, with everything the fitter needs about each.
struct SampleSet {
  GridSpec grid;
  uint64_t grid_nodes = 0;
  MaskCounts geometry;               ///< below_horizon and grazing counts
  std::vector<uint32_t> d_begin;     ///< samples of D cell c: [d_begin[c], d_begin[c+1])
  std::vector<uint16_t> f_node;      ///< F entry of each sample: its θd node (× nφd + φd node with F(θd, φd))
  std::vector<uint16_t> gi0, go0;    ///< G interpolation (i0; i1 = i0 + 1 unless clamped)
  std::vector<float> gti, gto;       ///< G interpolation weights t
  std::vector<uint8_t> gpi0, gpo0, gpi1, gpo1;  ///< G azimuth interpolation (nodes; periodic)
  std::vector<float> gpti, gpto;                ///< and its weights t (all 0 with one φ node)
  std::vector<float> inv_cc;         ///< 1 / (cos θi cos θo)
  std::vector<float> wvi;            ///< wV · wI (METHOD.md weights; see weights.h)
  std::vector<uint8_t> grazing80;    ///< θi or θo > 80° (for error reports)
  std::vector<Vec3> wi, wo;          ///< the direction pair of each sample
  std::vector<uint32_t> node;        ///< the flat grid index of each sample (ascending)
  size_t size() const { return f_node.size(); }
};

SampleSet make_sample_set(const GridSpec& grid);

/// Resampled values of every band at the samples of a SampleSet.
struct Resampled {
  SampleSet samples;
  std::vector<float> wavelengths;    ///< the bands (nm), or RGB nominal wavelengths
  BandKind kind = BandKind::Spectral;
  std::vector<float> values;         ///< [band][sample]; masked values are NaN
  std::vector<MaskCounts> masked;    ///< per band: value reasons (nan, inf, negative, huge)
  uint64_t no_data = 0;              ///< samples (nodes) where the data hold no measurement
  double seconds = 0;
  const float* band(size_t b) const { return values.data() + b * samples.size(); }
};

/// Evaluate `brdf` on the grid. wavelengths empty: the BRDF's own bands (all of them, via
/// eval_bands); otherwise eval() at those wavelengths. An analytic model with no bands needs
/// explicit wavelengths.
Resampled resample(const Brdf& brdf, const GridSpec& grid, std::span<const float> wavelengths,
                   bool progress = true);

}  // namespace facet::compress
