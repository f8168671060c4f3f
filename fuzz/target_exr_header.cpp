// Fuzz target: the EXR header walk alone (render::exr_data_window, renderer/image/image.cpp), the
// guard that reads the data window and channel count before OpenEXR allocates by them. No
// OpenImageIO here, so it runs thousands of times faster than the exr target (whose every input
// costs an OpenImageIO open): deep enough for the walk's own arithmetic — attribute sizes,
// names without their NUL, a header cut anywhere, windows of any 32-bit corners.
#include <cstdlib>

#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"
#include "renderer/image/image.h"

namespace facet::fuzz {

int fuzz_exr_header(const uint8_t* data, size_t size) {
  const std::string path = write_input("header.exr", data, size);
  int64_t w = 0, h = 0;
  int channels = 0;
  if (render::exr_data_window(path, w, h, channels)) {
    // a window of two 32-bit corners is at most 2^32 a side; a channel count fits an int
    if (w > (int64_t(1) << 32) || h > (int64_t(1) << 32) || w < -(int64_t(1) << 32) || h < -(int64_t(1) << 32) ||
        channels < 0)
      std::abort();
  }
  return 0;
}

}  // namespace facet::fuzz
