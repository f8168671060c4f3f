// A corrected fit: the factored model of an RGL measured BSDF (Dupuy & Jakob 2018; REFERENCES.md
// §1) seen through the file's own parameterisation, times a small luminance correction per
// incidence (issue 20). The factored fit alone misses the file in two ways of about the same
// size on the Morpho (6 % each in the image): its own error at the file's nodes, and the file's
// interpolant between incidences, which a model evaluated at the true directions does not have
// (bench/bench_file_correction.cpp measured both). Decoded, a corrected fit is a table set like
// the file's — the same incidences, the same warp of the outgoing square through a vndf made
// from the file's ndf — so RglBrdf evaluates and samples it as it does the file, and the
// correction, fitted there, removes what the fit misses at the resolution it is given.
//
// What is stored, in a tensor file (the RGL container, brdf/rgl/tensor_file.h), fields:
//   corrected_fit_version u32 [1]; description u8; phi_i, theta_i f32 (the file's incidences);
//   ndf f16 [H, W] (the file's, resampled to at most 64 a side, over its largest value);
//   tables u32 [2] (N, the data nodes a side, and the vndf's side); fit u8 [bytes] (the
//   .fbrdf, as `facet fit` writes it); correction f16 [Nφ, Nθ, M, M] (natural log of the
//   luminance ratio file / fit, bilinear over the warped square, nodes at k / (M − 1)).
// Decoding: σ from the ndf (projected_area) and the vndf from both (vndf_tables), as the
// virtual acquisition makes them (brdf/rgl/acquisition.h); the fit measured at the N × N nodes
// of every incidence (acquire_values); every band of a node times exp(correction there). Loaded
// for rendering, the decoded spectra are then held as a basis (kCorrectedFitBasisRank below).
//
// The correction: at each node, the log of the file's luminance over the fit's (CIE ȳ weights
// over the fit's bands; Rec. 709 for RGB), clamped to ±ln 100, where both are positive;
// fitted per incidence to the M × M bilinear grid by least squares (every node alike, a small
// ridge term for cells no node reaches). M = N makes the luminance exact at every node.
#pragma once

#include <cstdint>
#include <string>

#include "brdf/brdf.h"
#include "brdf/measured_file.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/tensor_file.h"

namespace facet::compress {

inline constexpr uint32_t kCorrectedFitVersion = 1;
inline constexpr uint32_t kMaxCorrectionGrid = 64;
/// The basis a loaded corrected fit holds its decoded spectra in (hold_spectra_as_basis, the
/// eye's norm). Why 24: on the Morpho's tiny+c8 (144 bands) the luminance is within 6e-4 of the
/// band-by-band decode from rank 12 on, but nrmse_cos against the file, every band alike, reads
/// 0.114 / 0.100 / 0.0952 / 0.0949 at ranks 12 / 16 / 24 / 32 against 0.0947 band by band
/// (bench_basis_form --measured): 24 is where the spectra's own error stops showing, at 30 MB
/// in memory (93 MB band by band) and 0.49 µs an evaluation (0.68).
inline constexpr int kCorrectedFitBasisRank = 24;

struct CorrectionOptions {
  uint32_t grid = 8;     ///< M: the correction's nodes a side, 2 .. min(N, kMaxCorrectionGrid)
  /// The stored ndf's nodes a side at most (the file's resampled bilinearly; on the Morpho the
  /// image error is the same with 64² as with the file's 128², 1.3 %, and 1.6 % with 32²).
  uint32_t ndf_side = 64;
  bool progress = false;
};

struct CorrectedFitStats {
  uint64_t bytes = 0;      ///< the corrected fit's file
  uint64_t fit_bytes = 0;  ///< of which the .fbrdf
  uint32_t grid = 0;       ///< M
  size_t bands = 0;        ///< the fit's bands (RGB: 3)
  size_t incidences = 0;
  double log_rms_before = 0;  ///< RMS over nodes of ln(file / fit), luminance
  double log_rms_after = 0;   ///< ... of ln(file / (fit · correction))
  double seconds = 0;
};

/// Correct the fit `fit_path` (an .fbrdf of the RGL file `measured_path`, over bands of it) and
/// write the result atomically to `out`. Refused, naming the file: a measured file that is not
/// a plain RGL file, a fit that is not an .fbrdf or whose bands are not the file's, a grid
/// outside 2 .. min(N, kMaxCorrectionGrid).
CorrectedFitStats write_corrected_fit(const std::string& measured_path, const std::string& fit_path,
                                      const std::string& out, const CorrectionOptions& options);
/// Why a measured file cannot have its fit corrected ("" if it can): a plain RGL file (spectral
/// or RGB) is needed, not MERL, a spectral pack or a corrected fit.
std::string correction_refusal(const std::string& measured_path);
/// Throws, naming the file, if `measured_path` cannot be corrected at `grid` (checked before a fit
/// that is to be corrected, so that it does not fail after the fit).
void check_correctable(const std::string& measured_path, uint32_t grid);
/// Whether a tensor file is a corrected fit (holds a corrected_fit_version field).
bool is_corrected_fit(const TensorFile& file);
/// ... and of a file (false for anything that is not a readable tensor file).
bool is_corrected_fit(const std::string& path);
/// Decode into RGL tables (the bands LoadOptions asks for, as read_rgl_tables does). Every field
/// is checked (dtype, shape, finite, ranges); errors name the file and the field. basis_rank > 0:
/// the decoded spectra are then held as a basis of that rank (hold_spectra_as_basis, the eye's
/// norm), as loading for rendering does; 0: band by band, as unpacking does.
RglTables read_corrected_fit(const TensorFile& file, const LoadOptions& options = {}, int basis_rank = 0);
/// The decoded tables as a material (RglBrdf), spectra held as a basis of kCorrectedFitBasisRank.
BrdfPtr load_corrected_fit(const std::string& path, const LoadOptions& options = {});
/// `facet pack --unpack` (and Python's facet.unpack): a corrected fit or a spectral pack decoded
/// into the plain RGL file `out` (every band); anything else is refused, naming `in`. Returns
/// the bytes written.
uint64_t unpack_to_rgl(const std::string& in, const std::string& out);
/// `facet info`'s summary: the grid, the fit's size and bands.
std::string describe_corrected_fit(const std::string& path);

}  // namespace facet::compress
