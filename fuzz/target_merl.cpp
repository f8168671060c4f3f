// Fuzz target: MERL .binary files (brdf/merl/merl_brdf.h). A file the reader can accept is
// 35 MB (three int32 dimensions and 90·90·180·3 doubles), far beyond what a fuzzer mutates,
// so the input is used two ways, chosen by its first byte:
//   even: the rest is the file, as it is (dimensions, sizes, truncation);
//   odd:  the rest is the 12-byte header and a block of doubles; if the header holds the
//         format's dimensions (90, 90, 180) the block is repeated to fill the full file: the
//         value checks (NaN, Inf, negative = no data, all no data) and a load that succeeds.
//         Any other header is written as it is (the reader refuses it before the size).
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
  const bool full = data[0] % 2 == 1;
  if (!full) {
    path = write_input("input.binary", data + 1, size - 1);
  } else {
    if (size < 1 + 12 + 8) return 0;
    int32_t dims[3];
    std::memcpy(dims, data + 1, 12);
    const uint8_t* block = data + 13;
    size_t block_bytes = (size - 13) / 8 * 8;
    const bool format_dims = dims[0] == MerlBrdf::kThetaH && dims[1] == MerlBrdf::kThetaD && dims[2] == MerlBrdf::kPhiD;
    if (!format_dims) {
      path = write_input("input.binary", data + 1, size - 1);
    } else {
      const uint64_t bytes = uint64_t(MerlBrdf::kCells) * 3 * 8;
      std::vector<uint8_t> file(12 + bytes);
      std::memcpy(file.data(), dims, 12);
      for (uint64_t i = 0; i < bytes; i += block_bytes)
        std::memcpy(file.data() + 12 + i, block, std::min<uint64_t>(block_bytes, bytes - i));
      path = write_input("input.binary", file.data(), file.size());
    }
  }
  try {
    // A full-size file costs ~1 s per pass under the sanitizers: read it once.
    if (!full) {
      (void)detect_measured_format(path);
      (void)describe_merl(path);
    }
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
