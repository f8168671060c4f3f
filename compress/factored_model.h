// The factored microfacet model of METHOD.md, extended to a sum of lobes, one set of tables per
// band and lobe:
//   ρM = ρd·Q(θi)·Q(θo) + Σ_k ρs_k · D_k(θh, φh) · F_k(θd) · G_k(θi) · G_k(θo) / (cos θi · cos θo),
// Q ≡ 1 (the paper's constant ρd) unless the model carries a diffuse shape: Q on G's elevation
// nodes, linear between them, Q(0) = 1 as fitted, one per band (a base seen through a coat dims
// toward grazing as (1 − F(θi))(1 − F(θo)), which a constant cannot; presets.cpp says where it
// is used),
// and FactoredBrdf, the model as a facet::Brdf (evaluation at any wavelength by interpolating
// between the fitted bands, importance sampling driven by the lobes' D).
// One lobe (K = 1) is the paper's model. Why several: a product D(θh)·F(θd) is a rank-1
// approximation of the (θh, θd) table; the specular peak of glossy dielectrics grows toward
// grazing *and narrows* there, which F can follow but one D cannot. K non-negative lobes are a
// rank-K non-negative factorisation (Lawrence et al. 2004; REFERENCES.md §5): a narrow lobe
// whose F rises at grazing beside a wider one whose F does not (the fit: fitter.h). Where the
// data's peak narrows toward grazing, the grid carries a narrowing table W(θd) (narrowing.h,
// measured from the data before the fit) and every lobe's D is read at θh' with
// tan θh' = tan θh / W(θd): a GGX lobe whose roughness falls with θd is then one table.
// Tables and interpolation (our decisions): D lives on the (θh, φh) nodes of the fit grid and
// is bilinearly interpolated, periodic in φh with the grid's period (π for data symmetric
// under a half turn, 2π for data without that symmetry; any 2π/k is accepted); F on the θd
// nodes, linear; G on its own axes (elevation with nodes at both ends of [0, π/2], and
// optionally azimuth), bilinear, its last elevation node (the horizon) fixed at 0 so that
// G(θ)/cos θ stays finite at grazing. All lobes share the grid, so one lookup of the
// interpolation positions serves every band and lobe. At a fit-grid node D and F take exactly
// their table entry, so the fit's parameterisation is the evaluator's.
// Beyond the fit's domain (cos θ < kGrazingCos, θ > 89.43°: resample.h masks those nodes) a
// direction is raised to its edge before the lookup: the model does not extrapolate where it saw
// no data (measured: a very rough GGX fitted without this rose to 8x its data's largest value
// at θ = 89.8°, where D and F met at entries that no data pair had combined).
// Sampling: a half vector h from a piecewise 2-D distribution over (θh, φh ∈ [0, 2π)) cells
// proportional to the lobes' band-averaged retro-reflection Σ_k ρs_k·D_k·F_k(0)·G_k(θh, φh)²
// (the max over each cell's corners and centre; D alone can hold mass near the horizon, which
// G cancels and which reflects below it) times the cell's ∫ cos θ sin θ; inside a cell sin²θ
// and φ are uniform, so the density of h is
// ∝ cos θh there; wo = reflect(wi, h), pdf = p(h) / (4 |wi·h|). With a narrowing table the
// cells are over θh' and a drawn h' is narrowed by W_s = W(θd = θi) (the mirror configuration's):
// tan θh = W_s tan θh', the density times dω'/dω = cos³θh' / (W_s² cos³θh). Mixed with cosine sampling with
// weight w_diffuse = A_d / (A_d + A_s) clamped to [0.05, 0.95] (A_d = π·mean ρd, A_s =
// Σ_k 4·mean ρs_k·∫D_k cos·F_k(0)·G_k(0)², the normal-incidence albedos of the terms), so the
// whole hemisphere keeps a non-zero pdf. The pdf does not depend on wavelength.
// A model may carry a residual (ResidualTable, issue 20): a multiplicative correction
// exp(r_b(θh', φh, θd, φd)) of the whole model, r on a coarse 4-D grid of its own (θh' is D's
// coordinate, after the narrowing), quadrilinear, stored as a spectral basis (r_b = Σ_j c_bj·B_j:
// a few tables for every band). The lobes are a low-rank form; what no product of 1-D and 2-D
// factors holds (the Morpho wing's ridge highlight, the residual error that rises with θh and
// toward θd 85°) the table corrects where the data put it. It is fitted last, to the log ratio
// of the data to the model as it is stored (compress/residual.h). The sampler ignores it (the
// pdf is the lobes'; sampling stays unbiased, a residual far from 1 only adds variance).
// Each band may carry a clamp (BandTables::fr_max, the fit sets it to kFitBoundFactor times the
// band's largest data value): the model never returns more.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "brdf/util/interval_index.h"
#include "compress/grid.h"

namespace facet::compress {

/// One band's tables of one lobe. Lobe 0 (FactoredModel::bands) also carries the band's ρd and
/// clamp; in the further lobes (FactoredModel::extra_lobes) ρd is 0 and the clamp unused.
struct BandTables {
  float rho_d = 0, rho_s = 0;
  /// The largest value the model returns (a clamp; compress.h sets it to kFitBoundFactor times
  /// the band's largest data value): +inf for none.
  float fr_max = std::numeric_limits<float>::infinity();
  std::vector<float> D, F, G;  ///< sizes d_size(), θd.n, g_size() (G: [θ node][φ node])
  /// The diffuse shape Q on G's elevation nodes (lobe 0 only; empty: Q ≡ 1, a constant ρd).
  std::vector<float> Q;
};

/// The most lobes a model (and an .fbrdf file) may have.
constexpr size_t kMaxLobes = 16;

/// The largest |r| a residual may apply, exp(±kMaxLogResidual) (the fit bounds its tables to
/// it; the evaluator clamps the sum to it).
constexpr float kMaxLogResidual = 8.f;
/// The most rows a residual's spectral basis may have.
constexpr int kMaxResidualRank = 64;

/// The residual of a model (see the header comment): r_b(x) = Σ_j coeffs[b·rank + j]·B_j(x),
/// B_j the rows of `basis` on the 4-D grid of the axes, flat index ((ih·nφh + jh)·nθd + id)·nφd + kd.
struct ResidualTable {
  Axis theta_h, phi_h, theta_d, phi_d;  ///< θh' (square-root spaced), φh (the grid's period), θd, φd (period π)
  int rank = 0;                         ///< 0: no residual
  std::vector<float> basis;             ///< rank × size()
  std::vector<float> coeffs;            ///< bands × rank
  bool empty() const { return rank == 0; }
  size_t size() const { return size_t(theta_h.n) * size_t(phi_h.n) * size_t(theta_d.n) * size_t(phi_d.n); }
};

struct FactoredModel {
  GridSpec grid;
  std::vector<float> wavelengths;
  BandKind kind = BandKind::Spectral;
  bool two_sided = false;
  std::vector<BandTables> bands;  ///< per band: ρd, the clamp and lobe 0
  /// Lobes 1 .. K−1, [lobe − 1][band]: ρs, D, F, G of each (ρd = 0; the clamp is lobe 0's).
  std::vector<std::vector<BandTables>> extra_lobes;
  ResidualTable residual;  ///< the residual correction (empty: none)
  std::string source;  ///< description of what was fitted
  size_t lobes() const { return 1 + extra_lobes.size(); }
  /// ρd·Q(θi)·Q(θo) rather than a constant ρd (every band's Q on G's elevation nodes).
  bool has_diffuse_shape() const { return !bands.empty() && !bands[0].Q.empty(); }
  /// Check sizes, finiteness and non-negativity; throws naming `what`.
  void validate(const std::string& what) const;
};

/// Check a model's bands: spectral wavelengths finite, positive and increasing; RGB exactly the
/// three channels in R, G, B order (kRgbNominal). Throws naming `what`. Called by validate()
/// and by the fitter before any work.
void validate_bands(BandKind kind, std::span<const float> wavelengths, const std::string& what);

/// Interpolation positions of one direction pair, shared by all bands.
struct Lookup {
  Lerp th, ph, td, gi, go;
  Lerp gpi, gpo;  ///< G's azimuth positions of wi and wo (all 0 with one azimuth node)
  Lerp fpd;       ///< F's φd position (0 with F of θd alone)
  float inv_cc = 0;
  float theta_hp = 0, phi_h = 0, theta_d = 0, phi_d = 0;  ///< the angles (θh': D's coordinate; φd only when asked)
};
/// False if either direction is below the horizon (the model is 0 there). need_phi_d: compute
/// Lookup::phi_d even where F has no φd axis (a residual needs it).
bool make_lookup(const GridSpec& g, const Vec3& wi, const Vec3& wo, Lookup& l, bool need_phi_d = false);
/// The residual grid's 16 corners around a lookup's angles: flat indices and quadrilinear weights.
void residual_corners(const ResidualTable& r, const Lookup& l, uint32_t idx[16], float w[16]);
/// The residual's basis rows at a lookup's angles (quadrilinear), rows[0 .. rank).
void residual_rows(const ResidualTable& r, const Lookup& l, float* rows);
/// One band's log factor Σ_j c_bj·rows[j], clamped to ±kMaxLogResidual.
inline float residual_log(const ResidualTable& r, size_t band, const float* rows) {
  const float* c = r.coeffs.data() + band * size_t(r.rank);
  float s = 0;
  for (int j = 0; j < r.rank; ++j) s += c[j] * rows[j];
  return s < -kMaxLogResidual ? -kMaxLogResidual : s > kMaxLogResidual ? kMaxLogResidual : s;
}
/// The residual's axes for a fit grid (θh' square-root spaced as D's, φh with the grid's period
/// and one node where the grid has one, θd, φd periodic over [0, π)).
ResidualTable residual_axes(const GridSpec& g, int n_theta_h, int n_phi_h, int n_theta_d, int n_phi_d);
/// One band of one lobe (lobe 0 with ρd and the clamp; for the whole model: FactoredBrdf).
float eval_tables(const BandTables& t, const GridSpec& g, const Lookup& l);
/// D at (θh, φh) (bilinear; used by the sampler and the normalisation).
float eval_d(const std::vector<float>& D, const GridSpec& g, float theta_h, float phi_h);
/// The shape the fit keeps G in (fitter.h), the one rule for every G: the pole nodes one value
/// (their mean), then in every azimuth column non-increasing in θ and falling no faster than
/// cos² per node, the horizon row 0. `has_data` (optional, one flag per node): a node no data
/// touched first continues its neighbour's G/cos (the level at the data's edge, not a free
/// extrapolation). A table already in the shape is left unchanged. The fitter applies it to
/// every G step; the writer and the reader to a G rebuilt from a spectral basis, whose
/// truncation and rounding can leave it a little outside.
template <class T>
void project_g_shape(std::vector<T>& G, const GridSpec& grid, const std::vector<uint8_t>* has_data = nullptr);
/// ∫ D(h) cos θh dh over the hemisphere (φh over the whole circle, whatever the grid's period):
/// exact along φh for the interpolated table, the midpoint rule on the D cells along θh.
double d_cos_integral(const std::vector<double>& D, const GridSpec& g);

class FactoredBrdf final : public Brdf {
 public:
  explicit FactoredBrdf(FactoredModel model);
  std::string describe() const override;
  std::span<const float> bands() const override { return model_.wavelengths; }
  BandKind band_kind() const override { return model_.kind; }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  bool two_sided() const override { return model_.two_sided; }
  /// No azimuth in D and G (fitted to data measured isotropic, symmetry.h).
  bool isotropic() const override { return model_.grid.phi_h.n == 1 && model_.grid.g_phi.n == 1; }
  /// Where the model reflects, for a virtual acquisition of it (`facet export`) to place its
  /// nodes, as the RGL pipeline places them by an NDF estimated from retro-reflection: the
  /// band-averaged retro-reflection of the lobes, Σ_k ρs_k·D_k(h)·F_k(0)·G_k(θh, φh)²,
  /// normalised to ∫ D cos θh dh = 1, mixed with the diffuse term's 1/π by the sampler's
  /// diffuse weight.
  std::optional<float> ndf(const Vec3& h) const override;
  /// Every band's tables as evaluated (float; the file holds them as spectral bases in half
  /// precision, so this is more than the file), the residual's and the sampler's.
  size_t memory_bytes() const override;

  const FactoredModel& model() const { return model_; }
  float diffuse_weight() const { return w_diffuse_; }

 private:
  void build_sampler();
  /// The lobes' retro-reflection Σ_k ρs_k·D_k·F_k(0)·G_k(θh, φh)², band-averaged, on the D
  /// nodes: what the sampler draws half vectors from, and ndf() normalised.
  std::vector<float> retro_table() const;
  float pdf_h(const Vec3& h) const;
  /// The narrowing W the sampler scales half vectors by for this wi (1 without narrowing).
  float sampling_narrowing(const Vec3& wi) const;
  int phi_cell(const Vec3& h) const;  ///< the sampler's column holding h's azimuth
  bool to_upper(Vec3& wi, Vec3& wo) const;
  float eval_band(size_t b, const Lookup& l, const float* rrows) const;  ///< (ρd + Σ lobes)·residual, clamped
  /// The lookup of a pair (false: the model is 0 there), and the residual's rows at it.
  bool lookup(const Vec3& wi, const Vec3& wo, Lookup& l, float* rrows) const;

  FactoredModel model_;
  // Half-vector sampler: cells nt × np over θ ∈ [0, π/2] (edges theta_edges_) × φ ∈ [0, 2π).
  int nt_ = 0, np_ = 0;
  std::vector<double> theta_edges_;
  std::vector<float> cell_pdf_;       ///< probability of each cell
  std::vector<float> cdf_;            ///< cumulative over cells (row-major θ then φ)
  std::vector<float> sin2_edges_;     ///< sin² of theta_edges_ (increasing)
  std::vector<float> row_scale_;      ///< per θ row: 1 / (∫ cos θ sin θ dθ · Δφ)
  std::vector<float> col_cos_, col_sin_;  ///< cos φ, sin φ at the np_ + 1 column edges
  float w_diffuse_ = 1.f;
  std::vector<float> ndf_;  ///< ndf()'s table on the D nodes: retro_table() normalised
  IntervalIndex band_index_;  ///< over model_.wavelengths (spectral models)
  IntervalIndex cell_index_;  ///< over (0, cdf_...): interval k is upper_bound(cdf_)'s cell k
  IntervalIndex row_index_;   ///< over sin2_edges_: the θ row of a sin²θ
};

}  // namespace facet::compress
