// PLACEHOLDER until the compression layer lands (issue 3).
#include "compress/compress.h"

#include <cstring>
#include <fstream>

#include "brdf/util/error.h"

namespace facet::compress {
BrdfPtr compressed_from_file(const std::string& path, const CompressOptions&) { fail(path, ": compression not built yet"); }
BrdfPtr load_fbrdf(const std::string& path) { fail(path, ": .fbrdf reader not built yet"); }
std::string describe_fbrdf(const std::string& path) { fail(path, ": .fbrdf reader not built yet"); }
bool is_fbrdf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  return in.gcount() == 8 && std::memcmp(head, "FBRDF\0\0\0", 8) == 0;
}
}  // namespace facet::compress
