// Fuzz target: the MERL parser on a reduced table (brdf/merl/merl_table.h). The format's own
// table is 90·90·180·3 doubles (35 MB), which keeps fuzz_merl at a few executions a second;
// here the same parser code (header, size, every value's checks, the scaling) reads a table
// of 3 × 2 × 4 cells, a 588-byte file, so that the fuzzer reaches the value checks (NaN, Inf,
// negative = no data, too large) at thousands of executions a second. The input is the file,
// as it is.
#include <vector>

#include "brdf/merl/merl_table.h"
#include "brdf/util/error.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"

namespace facet::fuzz {

int fuzz_merl_reduced(const uint8_t* data, size_t size) {
  const std::string path = write_input("input.binary", data, size);
  try {
    const merl_detail::TableDims dims{kMerlReducedDims[0], kMerlReducedDims[1], kMerlReducedDims[2]};
    std::vector<float> v = merl_detail::read_table(path, dims);
    // What a reader does next: count the no-data cells (a cell is no-data in any channel).
    size_t no_data = 0;
    const size_t cells = dims.cells();
    if (v.size() != 3 * cells) __builtin_trap();
    for (size_t i = 0; i < cells; ++i) no_data += v[i] < 0 || v[cells + i] < 0 || v[2 * cells + i] < 0;
    if (no_data > cells) __builtin_trap();
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
