// The fields of an RGL measured BSDF file (Dupuy & Jakob 2018; REFERENCES.md §1) as plain
// arrays: what a file holds, checked field by field (dtype, shape, value ranges, NaN/Inf) when
// read, and written back as a tensor file. Virtual acquisition fills one of these; RglBrdf is
// built from one.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/rgl/tensor_file.h"

namespace facet {

/// The most basis vectors a table set's spectra may be held as (RglTables::basis).
inline constexpr size_t kMaxBasisRank = 64;

struct RglTables {
  std::string description;
  std::vector<float> phi_i, theta_i;  ///< incidence grid, radians, ascending
  uint32_t ndf_h = 0, ndf_w = 0;      ///< ndf [H, W]: y = φ, x = θ on the unit square
  std::vector<float> ndf;
  uint32_t sigma_h = 0, sigma_w = 0;  ///< sigma [H, W], same square map of wi
  std::vector<float> sigma;
  uint32_t vndf_h = 0, vndf_w = 0;    ///< vndf [Nφ, Nθ, H, W]
  std::vector<float> vndf;
  uint32_t n = 0;                     ///< data tables are N × N
  std::vector<float> luminance;       ///< [Nφ, Nθ, N, N]
  bool rgb = false;
  /// Spectral files: the wavelengths (nm) of the bands held in `values` (all of the file's, or
  /// the subset a LoadOptions range asked for). RGB files: empty.
  std::vector<float> wavelengths;
  /// spectra [Nφ, Nθ, Nb, N, N] (Nb = wavelengths.size()), or rgb [Nφ, Nθ, 3, N, N]; with a
  /// basis (below), the spectra's coefficients [Nφ, Nθ, K, N, N].
  std::vector<float> values;
  /// Spectral tables may hold their spectra as a basis across bands (spectral packs and
  /// corrected fits, decoded for rendering): basis [K, Nb] over `wavelengths`, band b of a node
  /// max(0, Σ_k basis[k, b] · coefficient_k). Empty: `values` holds the spectra themselves.
  /// A K-band node costs K floats instead of Nb (the Morpho's 144 bands: 75 MB or ~5 MB).
  std::vector<float> basis;
  std::vector<uint8_t> valid;  ///< RGB files: bit-packed mask of measured nodes (may be empty)
  uint8_t jacobian = 1;

  // What the file held (for describing it); equal to the above for a full load.
  uint32_t file_band_count = 0;  ///< bands in the file (3 for RGB)
  uint32_t first_band = 0;       ///< index in the file of the first band held

  size_t n_phi() const { return phi_i.size(); }
  size_t n_theta() const { return theta_i.size(); }
  size_t n_bands() const { return rgb ? 3 : wavelengths.size(); }
  bool isotropic() const { return phi_i.size() <= 2; }
  /// K of the basis form (0: the spectra themselves).
  size_t basis_rank() const { return basis.empty() || wavelengths.empty() ? 0 : basis.size() / wavelengths.size(); }
  /// Values per node: the bands, or K coefficients.
  size_t values_per_node() const { return basis.empty() ? n_bands() : basis_rank(); }
  /// Anisotropic files cover 2π/reduction of φi (1, 2 or 4); isotropic files: 1.
  int reduction() const;
};

/// Read and check every field of an RGL file. Only the bands in [lambda_min, lambda_max] plus
/// the nearest band outside on each side are copied out of the file. Errors name the file,
/// the field and what was expected.
RglTables read_rgl_tables(const TensorFile& file, const LoadOptions& options = {});

/// Check a set of tables for consistency (shapes, ranges, finite values); `where` names them in
/// errors. read_rgl_tables and write_rgl_file call it.
void check_rgl_tables(const RglTables& t, const std::string& where);

/// The spectra of basis-form tables decoded into `values` (the basis cleared); other tables
/// are left as they are.
void expand_basis(RglTables& t);

/// Write the tables as an RGL tensor file (all bands held; atomic: temp file + rename). Tables
/// in basis form are written decoded.
void write_rgl_file(const std::string& path, const RglTables& t);

/// The bands [first, last] (indices) that a wavelength range needs: those inside it plus the
/// nearest one outside on each side. bands ascending, non-empty.
std::pair<uint32_t, uint32_t> rgl_band_range(const std::vector<float>& bands, float lambda_min,
                                             float lambda_max);

}  // namespace facet
