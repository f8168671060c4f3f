// The .fbrdf file: the fitted factored model, compact, versioned, checksummed.
// Layout (little-endian), version 7 (one or several lobes, their narrowing toward grazing, a
// diffuse shape, a residual; version 8 below). A model without a residual is written as version 6, one without
// the shape either as version 5, without the shape's section, and one without narrowing either
// as version 4, without the table:
//   magic    8 bytes "FBRDF\0\0\0"
//   u32 version (4) · u32 band count · u8 band kind (0 spectral, 1 RGB) · u8 two-sided ·
//   u8 precision (0 f32, 1 f16) · u8 reserved (0) · u32 lobe count K (1..16)
//   7 axes (θh, φh, θd, φd, G elevation, G azimuth, F azimuth), each: u32 nodes · u8 spacing ·
//   u8 node placement · u8 periodic · u8 reserved · f32 lo · f32 hi
//   version 5 on: u32 narrowing entries (= θd nodes; version 6: or 0) · f32 W[entries] (narrowing.h: D is
//   looked up at tan θh' = tan θh / W(θd); each in [kMinNarrowing, kMaxNarrowing])
//   u32 length + bytes: source description (UTF-8) · u32 length + bytes: fit summary (JSON)
//   f32 wavelengths[bands] · f32 ρd[bands] · f32 clamp[bands] (the largest value the model
//   returns, > 0, +inf for none)
//   version 6 only: u32 diffuse shape nodes (= G's elevation nodes) · per band vec Q[nodes]
//   (the diffuse term is ρd·Q(θi)·Q(θo), factored_model.h)
//   K lobes, each: u32 D basis rank r · u32 G basis rank j · f32 ρs[bands] · per band: vec F[θd
//     nodes × F azimuth nodes], vec G[G nodes × G azimuth nodes] (only when j = 0) · r = 0: per band vec D[θh·φh
//     nodes]; r > 0: r × vec basis row[θh·φh nodes] · f32 coefficients[bands × r] · j > 0: j ×
//     vec G basis row · f32 coefficients[bands × j]
//     (vec: f32 values; or, at f16, one f32 scale + u16 halves of value/scale; see half.h)
//   version 7 only: the residual (factored_model.h, ResidualTable): u32 rank r (1..64) · 4 axes
//     (θh', φh, θd, φd; as above) · r × vec basis row[product of the 4 axes' nodes] · f32
//     coefficients[bands × r]; in version 7 the diffuse shape's node count may be 0 (none)
//   u64 checksum: FNV-1a 64 of every byte before it.
// Version 8 (facet's isotropic fits: spectral bases for F and the diffuse shape Q): the layout
// above with three rank fields per lobe (D, G, F: u32 each), u32 Q basis rank after the diffuse
// shape's node count, F's and Q's tables per band or as a basis (rows, then one vec of
// coefficients over the bands per row: every basis's coefficients, the residual's too, are vecs
// in version 8), ρd and each lobe's ρs as one vec over the bands, and the residual's rank always
// present (0: none). sdk/FORMAT.md has the byte layout.
// Older versions, still read: version 3 (one lobe): the header's u32 after the reserved byte is
// D's basis rank, then G's basis rank, the same 6 axes, then wavelengths, ρd, ρs, clamp, per
// band F and G (no G basis), D (per band or basis), G's basis; version 2: no G basis rank and
// no 6th axis (G of elevation only); version 1: no clamp either.
// The reader checks the magic, the version, every count against its limits and the implied
// total size against the file size before allocating, the checksum, and that every value is
// finite (and every table ≥ 0); errors name the file and the field. Writes go to a temporary
// file renamed into place, so a failed write never leaves a half file.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "compress/factored_model.h"
#include "compress/spectral_basis.h"

namespace facet::compress {

enum class Precision : uint8_t { F32 = 0, F16 = 1 };
constexpr char kFbrdfMagic[8] = {'F', 'B', 'R', 'D', 'F', 0, 0, 0};
constexpr uint32_t kFbrdfVersion = 8;  ///< 4: several lobes; 5: the lobes' narrowing; 6: the diffuse shape; 7: the residual; 8: spectral bases for F and Q, f16 coefficients (each written only with one)

struct FbrdfContents {
  FactoredModel model;      ///< with D decoded from the basis where there is one
  Precision precision = Precision::F32;
  int rank = 0;
  int g_rank = 0;           ///< G's basis rank (version 3; 0: none)
  std::vector<std::pair<int, int>> lobe_ranks;  ///< per lobe: D's and G's basis ranks (lobe 0: rank, g_rank)
  std::vector<int> lobe_f_ranks;  ///< per lobe: F's basis rank (version 8; 0: none)
  int q_rank = 0;                 ///< the diffuse shape's basis rank (version 8; 0: none)
  std::string summary;      ///< the fit summary stored with it (JSON text), may be empty
  uint64_t file_bytes = 0;
  uint32_t version = 0;     ///< the file's format version
};

/// The spectral bases of one lobe's D, G and F tables, and (lobe 0 only) of the diffuse shape
/// Q (rank 0: none, every band stores its own). An F or Q basis needs version 8.
struct LobeBases {
  DBasis d, g, f, q;
};

/// Bytes of a vec of n values (f32: 4n; f16: its scale and n halves).
uint64_t fbrdf_vec_bytes(uint64_t n, Precision precision);
/// Bytes of a spectral basis of `rank` rows of `entries` values over nb bands: its rows, then its
/// coefficients (version 8: one vec over the bands per row; before: nb × rank f32).
uint64_t fbrdf_basis_bytes(uint64_t rank, uint64_t entries, uint64_t nb, Precision precision, uint32_t version);
/// Whether a model written with these bases is version 8 (an F or Q basis).
bool fbrdf_needs_version_8(const std::vector<LobeBases>& bases);

/// Bytes the file will have (for the compression ratio before writing). `bases`: empty (no
/// basis) or one per lobe.
uint64_t fbrdf_size(const FactoredModel& model, Precision precision, const std::vector<LobeBases>& bases,
                    const std::string& summary);
/// Write atomically. Where a lobe has a basis (rank > 0), its D is stored as basis +
/// coefficients and the model's own D tables are ignored; the same for G with a G basis, whose
/// tables the reader rebuilds and puts in the fit's shape (project_g_shape), as the fit did.
void write_fbrdf(const std::string& path, const FactoredModel& model, Precision precision,
                 const std::vector<LobeBases>& bases, const std::string& summary);
/// The same with lobe 0's bases given alone (null: none; a one-lobe model's usual case).
uint64_t fbrdf_size(const FactoredModel& model, Precision precision, const DBasis* basis,
                    const std::string& summary, const DBasis* g_basis = nullptr);
void write_fbrdf(const std::string& path, const FactoredModel& model, Precision precision,
                 const DBasis* basis, const std::string& summary, const DBasis* g_basis = nullptr);
std::vector<LobeBases> one_lobe_bases(const FactoredModel& model, const DBasis* basis, const DBasis* g_basis);
FbrdfContents read_fbrdf(const std::string& path);
/// The same from the file's bytes (an .fbrdf held inside another file); `path` names it in errors.
FbrdfContents read_fbrdf_bytes(const std::string& path, const std::vector<char>& data);
/// The bytes of an .fbrdf file, unparsed (size-checked as read_fbrdf checks it).
std::vector<char> read_fbrdf_file(const std::string& path);

uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace facet::compress
