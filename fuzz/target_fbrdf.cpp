// Fuzz target: .fbrdf files (compress/fbrdf_file.h). The file ends with an FNV-1a checksum of
// every byte before it, which a mutated input almost never matches; so when the first byte is
// odd the rest of the input gets a correct checksum appended, and the reader's checks past
// the checksum (finite values, tables ≥ 0, the basis) are fuzzed too. Even: taken as it is.
#include <cstring>
#include <vector>

#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/fbrdf_file.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"

namespace facet::fuzz {

int fuzz_fbrdf(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::vector<uint8_t> file(data + 1, data + size);
  if (data[0] % 2 == 1) {
    uint64_t h = compress::fnv1a64(file.data(), file.size());
    file.resize(file.size() + 8);
    std::memcpy(file.data() + file.size() - 8, &h, 8);
  }
  const std::string path = write_input("input.fbrdf", file.data(), file.size());
  try {
    (void)compress::is_fbrdf(path);
    compress::FbrdfContents c = compress::read_fbrdf(path);
    (void)c;
    (void)compress::describe_fbrdf(path);
    BrdfPtr b = compress::load_fbrdf(path);
    std::vector<float> lambda = {400.f, 550.f, 700.f}, out(3);
    const Vec3 dirs[] = {{0.f, 0.f, 1.f}, {0.6f, 0.f, 0.8f}, {0.f, -0.96f, 0.28f}};
    for (const Vec3& wi : dirs) {
      for (const Vec3& wo : dirs) {
        b->eval(wi, wo, lambda, out);
        b->pdf(wi, wo);
      }
      b->sample(wi, {0.25f, 0.5f});
    }
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
