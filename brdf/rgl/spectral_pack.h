// A spectral pack: a spectral RGL measured BSDF (Dupuy & Jakob 2018; REFERENCES.md §1) kept in
// its own parameterisation — the same incidences, the same warped outgoing nodes, the same
// ndf and σ — with its spectra reduced to a rank-K basis across bands. Decoded, it is an RGL
// table set again (RglBrdf evaluates and samples it as it does the file), so what a pack loses
// is the spectra's truncation and rounding and nothing of the file's interpolant between its
// incidences, which no table over (θh, φh, θd, φd) holds (issue 20: a residual table exact on
// its nodes left the Morpho image 5.6 % off the file; a pack of rank 6 reads under 0.4 %).
//
// What is stored, in a tensor file (the RGL container, tensor_file.h), fields:
//   pack_version u32 [1]; description u8; phi_i, theta_i, wavelengths f32; ndf, sigma f32
//   [H, W] (as the file has them); vndf_size u32 [2] (H, W); pack_basis f32 [K, Nλ];
//   pack_scale f32 [Nφ, Nθ, K]; pack_coeffs f16 [Nφ, Nθ, K, N, N] (each incidence's k-th
//   coefficient table over its largest magnitude, pack_scale); jacobian u8 [1]; pack_norm u8
//   (text: "cie" or "flat"); vndf f32 [Nφ, Nθ, H, W] only where it is not what vndf_tables()
//   recomputes from ndf and σ.
// Decoding: spectra = max(0, Σ_k basis_k · scale·coeff_k) (for rendering, the sum is taken where
// a value is looked up, from the coefficients interpolated there); the luminance table (the sampler's)
// from them with the acquisition's CIE ȳ weights; the vndf recomputed from ndf and σ as the
// acquisition makes it (acquisition.h, step 4) unless stored.
//
// The basis: the top-K right singular vectors of the spectra rows (one per incidence and
// outgoing node) scaled to unit norm, so a dim row counts as much as the peak. Norm "cie"
// weights each band by what the eye sees of it under D65 (Σ of the linear-sRGB colour weights,
// floored at 1 % of the largest), so the bands the eye barely sees take little of the basis;
// "flat" weighs every band alike. A row's coefficients are its projection in that norm.
#pragma once

#include <cstdint>
#include <string>

#include "brdf/measured_file.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/tensor_file.h"

namespace facet {

inline constexpr uint32_t kSpectralPackVersion = 1;
inline constexpr int kMaxPackRank = int(kMaxBasisRank);

struct SpectralPackOptions {
  int rank = 6;          ///< basis vectors, 1 .. min(bands, kMaxPackRank)
  bool cie_norm = true;  ///< fit in the norm the eye sees (false: every band alike)
};

struct SpectralPackStats {
  int rank = 0;
  size_t bands = 0;
  uint64_t bytes = 0;          ///< the pack file's size
  double row_rel_rms = 0;      ///< RMS over rows of |row − decoded| / |row| (every band alike)
  double row_rel_p99 = 0;      ///< its 99th percentile
  bool vndf_stored = false;    ///< the file's vndf is not the one recomputed from ndf and σ
  double vndf_rel_diff = 0;    ///< largest |file − recomputed| / largest value of its incidence
};

/// Fit a pack of spectral tables and write it atomically to path. RGB tables, a rank outside
/// 1 .. min(bands, kMaxPackRank) or tables that fail check_rgl_tables throw, naming `path`.
SpectralPackStats write_spectral_pack(const RglTables& tables, const std::string& path,
                                      const SpectralPackOptions& options);
/// Whether a tensor file is a spectral pack (holds a pack_version field).
bool is_spectral_pack(const TensorFile& file);
/// Decode a pack into RGL tables (the bands LoadOptions asks for, as read_rgl_tables does).
/// Every field is checked (dtype, shape, finite, ranges); errors name the file and the field.
/// as_basis: the spectra stay the pack's basis and coefficients (RglTables::basis; what loading
/// for rendering does, a K-th of the bands' memory), else they are decoded band by band.
RglTables read_spectral_pack(const TensorFile& file, const LoadOptions& options = {}, bool as_basis = false);
/// Hold spectral tables' spectra as a rank-`rank` basis fitted to them in a norm (as a pack's,
/// unrounded): RglTables::basis and the coefficients in `values`. Left as they are: RGB
/// tables, tables in basis form already, and a rank not below the bands (clamped to 1 .. 64).
void hold_spectra_as_basis(RglTables& t, int rank, bool cie_norm = true);
/// `facet pack` (and Python's facet.pack): the spectral RGL file `in` (every band) packed into
/// `out`. A pack, an RGB file or another format is refused, naming `in`.
SpectralPackStats pack_rgl_file(const std::string& in, const std::string& out, const SpectralPackOptions& options);
/// `facet pack --unpack`: the pack `in` decoded into the plain RGL file `out` (every band);
/// anything but a pack is refused, naming `in`. Returns the bytes written.
uint64_t unpack_rgl_file(const std::string& in, const std::string& out);
/// One line for `facet info`: rank, norm, bands, and whether the vndf is stored.
std::string describe_spectral_pack(const TensorFile& file);

}  // namespace facet
