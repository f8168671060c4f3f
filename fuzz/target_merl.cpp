// Fuzz target: MERL .binary files (brdf/merl/merl_brdf.h). A file the reader can accept is
// 35 MB (three int32 dimensions and 90·90·180·3 doubles), far beyond what a fuzzer mutates,
// so the input is used two ways, chosen by its first byte:
//   even: the rest is the file, as it is (dimensions, sizes, truncation);
//   odd:  the rest is the 12-byte header and a block of doubles, repeated to fill a file of
//         the size the header's dimensions imply (capped at the real format's size): the
//         value checks (NaN, Inf, negative = no data, all no data) and a load that succeeds.
#include <cstring>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/merl/merl_brdf.h"
#include "brdf/util/error.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"

namespace facet::fuzz {

int fuzz_merl(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string path;
  if (data[0] % 2 == 0) {
    path = write_input("input.binary", data + 1, size - 1);
  } else {
    if (size < 1 + 12 + 8) return 0;
    int32_t dims[3];
    std::memcpy(dims, data + 1, 12);
    const uint8_t* block = data + 13;
    size_t block_bytes = (size - 13) / 8 * 8;
    uint64_t cells = 1;
    for (int32_t d : dims) cells = d > 0 && d <= 1000 ? cells * uint64_t(d) : 0;
    uint64_t doubles = std::min<uint64_t>(cells * 3, uint64_t(MerlBrdf::kCells) * 3);
    std::vector<uint8_t> file(12 + doubles * 8);
    std::memcpy(file.data(), dims, 12);
    for (uint64_t i = 0; i < doubles * 8; i += block_bytes)
      std::memcpy(file.data() + 12 + i, block, std::min<uint64_t>(block_bytes, doubles * 8 - i));
    path = write_input("input.binary", file.data(), file.size());
  }
  try {
    (void)detect_measured_format(path);
    (void)describe_merl(path);
    auto m = MerlBrdf::load(path);
    std::vector<float> lambda = {465.f, 550.f, 610.f}, out(3), bands(3);
    const Vec3 dirs[] = {{0.f, 0.f, 1.f}, {0.6f, 0.f, 0.8f}, {0.f, -0.96f, 0.28f}};
    for (const Vec3& wi : dirs)
      for (const Vec3& wo : dirs) {
        m->eval(wi, wo, lambda, out);
        m->eval_bands(wi, wo, bands);
        m->pdf(wi, wo);
      }
    (void)m->describe();
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
