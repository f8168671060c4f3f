// Byte surgery on .fbrdf files for the readers' refusal tests: a file's bytes, and a copy with
// 4 bytes replaced at an offset and its checksum made right again (so that the reader's check
// of the field itself is what refuses it, not the checksum).
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "compress/fbrdf_file.h"

namespace facet::test {

inline std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

/// `bytes` with the 4 bytes at `at` replaced by *value and the checksum fixed, written to `path`.
inline std::string write_patched_fbrdf(const std::vector<char>& bytes, size_t at, const void* value,
                                       const std::string& path) {
  std::vector<char> d = bytes;
  std::memcpy(d.data() + at, value, 4);
  const uint64_t h = compress::fnv1a64(d.data(), d.size() - 8);
  std::memcpy(d.data() + d.size() - 8, &h, 8);
  std::ofstream(path, std::ios::binary).write(d.data(), std::streamsize(d.size()));
  return path;
}

}  // namespace facet::test
