// The .fbrdf file: the fitted factored model, compact, versioned, checksummed.
// Layout (little-endian), version 3 (version 2 files, without G's azimuth axis, and version 1
// files, without the clamp either, are still read):
//   magic    8 bytes "FBRDF\0\0\0"
//   u32 version (3) · u32 band count · u8 band kind (0 spectral, 1 RGB) · u8 two-sided ·
//   u8 precision (0 f32, 1 f16) · u8 reserved (0) · u32 basis rank (0: none) · version 3: u32
//   G basis rank (0: none)
//   5 axes (θh, φh, θd, φd, G), each: u32 nodes · u8 spacing · u8 node placement ·
//   u8 periodic · u8 reserved · f32 lo · f32 hi; version 3: a 6th axis, G's azimuth (one
//   node: G of elevation only; versions 1 and 2 have that)
//   u32 length + bytes: source description (UTF-8) · u32 length + bytes: fit summary (JSON)
//   f32 wavelengths[bands]
//   payload: f32 ρd[bands] · f32 ρs[bands] · f32 clamp[bands] (version 2: the largest value
//     the model returns, > 0, +inf for none) · per band: vec F[θd nodes], vec G[G nodes × G azimuth nodes] (not with a G basis) ·
//     rank 0: per band vec D[θh·φh nodes]; rank k: k × vec basis row[θh·φh nodes] ·
//     f32 coefficients[bands × k] · G basis rank j > 0: j × vec G basis row · f32 coefficients[bands × j]
//     (vec: f32 values; or, at f16, one f32 scale + u16 halves of value/scale; see half.h)
//   u64 checksum: FNV-1a 64 of every byte before it.
// The reader checks the magic, the version, every count against its limits and the implied
// total size against the file size before allocating, the checksum, and that every value is
// finite (and every table ≥ 0); errors name the file and the field. Writes go to a temporary
// file renamed into place, so a failed write never leaves a half file.
#pragma once

#include <cstdint>
#include <string>

#include "compress/factored_model.h"
#include "compress/spectral_basis.h"

namespace facet::compress {

enum class Precision : uint8_t { F32 = 0, F16 = 1 };
constexpr char kFbrdfMagic[8] = {'F', 'B', 'R', 'D', 'F', 0, 0, 0};
constexpr uint32_t kFbrdfVersion = 3;

struct FbrdfContents {
  FactoredModel model;      ///< with D decoded from the basis where there is one
  Precision precision = Precision::F32;
  int rank = 0;
  int g_rank = 0;           ///< G's basis rank (version 3; 0: none)
  std::string summary;      ///< the fit summary stored with it (JSON text), may be empty
  uint64_t file_bytes = 0;
  uint32_t version = 0;     ///< the file's format version
};

/// Bytes the file will have (for the compression ratio before writing).
uint64_t fbrdf_size(const FactoredModel& model, Precision precision, const DBasis* basis,
                    const std::string& summary, const DBasis* g_basis = nullptr);
/// Write atomically. With a basis (rank > 0), D is stored as basis + coefficients and the
/// model's own D tables are ignored; the same for G with a G basis, whose tables the reader
/// rebuilds and puts in the fit's shape (project_g_shape), as the fit did.
void write_fbrdf(const std::string& path, const FactoredModel& model, Precision precision,
                 const DBasis* basis, const std::string& summary, const DBasis* g_basis = nullptr);
FbrdfContents read_fbrdf(const std::string& path);

uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace facet::compress
