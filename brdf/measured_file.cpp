// Format detection and dispatch for measured BRDF files (see measured_file.h).
#include "brdf/measured_file.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "brdf/merl/merl_brdf.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/util/error.h"

namespace facet {

MeasuredFormat detect_measured_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open file");
  char head[12] = {};
  in.read(head, sizeof head);
  std::streamsize got = in.gcount();
  if (got == 12 && std::memcmp(head, "tensor_file\0", 12) == 0) return MeasuredFormat::Rgl;
  if (got >= 12) {
    // A MERL-like header: whatever the file's size, it is read as MERL, whose loader says what
    // the size should be (a cut or lengthened MERL file is not "not a measured BRDF file").
    int32_t dims[3];
    std::memcpy(dims, head, 12);
    if (merl_header_plausible(dims)) return MeasuredFormat::Merl;
  }
  return MeasuredFormat::Unknown;
}

namespace {

// What a file that is neither format holds at its start, said with what was expected.
[[noreturn]] void fail_unknown_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[12] = {};
  in.read(head, sizeof head);
  const std::streamsize got = in.gcount();
  std::string found;
  if (got < 12) {
    found = str("it holds only ", got, " bytes");
  } else {
    int32_t dims[3];
    std::memcpy(dims, head, 12);
    found = str("its first 12 bytes are neither the RGL magic nor MERL dimensions in 1..4096 (read as MERL: ", dims[0],
                " x ", dims[1], " x ", dims[2], ")");
  }
  fail(path, ": not a measured BRDF file: expected an RGL tensor file starting with 'tensor_file' or a MERL "
             ".binary file of 90x90x180x3 doubles; ", found);
}

}  // namespace

BrdfPtr load_measured(const std::string& path, const LoadOptions& options) {
  switch (detect_measured_format(path)) {
    case MeasuredFormat::Rgl: return load_rgl(path, options);
    case MeasuredFormat::Merl: return load_merl(path);
    default: fail_unknown_format(path);
  }
}

uint64_t measured_bytes(const std::string& path, size_t kept) {
  std::error_code ec;
  uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, ": cannot read the file size (", ec.message(), ")");
  if (detect_measured_format(path) != MeasuredFormat::Rgl) return size;
  TensorFile file(path);
  const TensorField* spectra = file.find("spectra");
  const TensorField* wl = file.find("wavelengths");
  if (!spectra || !wl || spectra->shape.size() != 5) return size;  // RGB (or not spectral)
  uint64_t bands = spectra->shape[2];
  if (kept >= bands) return size;
  uint64_t per_band = spectra->bytes / bands + wl->bytes / std::max<uint64_t>(1, wl->count());
  return size - (bands - kept) * per_band;
}

std::string describe_measured(const std::string& path) {
  switch (detect_measured_format(path)) {
    case MeasuredFormat::Rgl: return describe_rgl(path);
    case MeasuredFormat::Merl: return describe_merl(path);
    default: fail_unknown_format(path);
  }
}

}  // namespace facet
