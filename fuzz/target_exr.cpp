// Fuzz target: images as `facet compare` and `facet merge` read them (renderer/image/,
// analysis/compare/, renderer/merge/): the header (size, channels, metadata) and, for an image
// small enough to decode quickly (≤ 2^16 pixels), the pixels, the render-part checks of a
// merge (facet:* metadata, sample ranges, variance layer), a merge of the file with itself,
// the comparison of the image with itself, and masks and grazing flags read from it.
#include <OpenImageIO/imageio.h>

#include <vector>

#include "brdf/util/error.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"
#include "analysis/compare/image_compare.h"
#include "renderer/image/image.h"
#include "renderer/image/render_files.h"
#include "renderer/merge/render_merge.h"

namespace facet::fuzz {

int fuzz_exr(const uint8_t* data, size_t size) {
  // One thread, no OpenEXR thread pool: its per-thread line buffers and compressors are big
  // allocations that, under ASan, cost more than the parse itself.
  static const bool once = (OIIO::attribute("threads", 1), OIIO::attribute("exr_threads", -1), true);
  (void)once;
  // Each OpenImageIO read costs ~60 ms under ASan (it allocates a 64 MB conversion buffer):
  // the pixels are read once here, and again only for a file that passes as a render part.
  const std::string path = write_input("input.exr", data, size);
  try {
    render::ImageHeader h = render::read_image_header(path);
    if (int64_t(h.width) * h.height > (1 << 16)) return 0;
  } catch (const Error&) {
    return 0;
  }
  try {
    render::Image img = render::read_image(path);
    (void)analysis::mask_from_image(img, path);
    if (img.channels >= 2) (void)analysis::grazing_from_cosine_image(img, path);
    analysis::CompareOptions o;
    o.floor_absolute = 0.01;
    (void)analysis::compare_images(img, img, o);
  } catch (const Error&) {
  }
  try {
    render::RenderPart p = render::read_render_part(path);
    try {
      render::check_render_parts({p, p});
    } catch (const Error&) {
    }
    render::MergedRender m = render::merge_render_files({path});
    (void)m;
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
