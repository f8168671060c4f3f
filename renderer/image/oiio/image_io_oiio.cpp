// The image module (libfacet_image_io.so): facet's only calls into OpenImageIO, behind the
// table of renderer/image/image_io_module.h. It opens, decodes and writes image files and does
// nothing else: size limits, channel selection, tone mapping and the temporary-then-rename
// writes are in renderer/image/image.cpp, which loads this module with dlopen on first use.
// Built as a shared module linking OpenImageIO only (renderer/CMakeLists.txt); the fuzz build
// links it into its executables instead (FACET_IMAGE_IO_STATIC).
#include <OpenImageIO/imageio.h>

#include <exception>
#include <memory>

#include "renderer/image/image_io_module.h"

namespace facet::render::image_io {

struct Reader {
  std::unique_ptr<OIIO::ImageInput> in;
};

namespace {

OIIO::TypeDesc oiio_type(PixelType t) {
  switch (t) {
    case PixelType::uint8: return OIIO::TypeDesc::UINT8;
    case PixelType::half: return OIIO::TypeDesc::HALF;
    case PixelType::float32: break;
  }
  return OIIO::TypeDesc::FLOAT;
}

Reader* open_file(const char* path, FileSpec* out, std::string* error) noexcept try {
  auto in = OIIO::ImageInput::create(path);
  if (!in) {  // no reader for the extension: let OpenImageIO look at the content
    in = OIIO::ImageInput::open(path);
    if (!in) {
      *error = OIIO::geterror();
      return nullptr;
    }
  } else {
    OIIO::ImageSpec spec;
    if (!in->open(path, spec)) {
      std::string err = in->geterror();
      *error = err.empty() ? "not a valid " + std::string(in->format_name()) + " file" : err;
      return nullptr;
    }
  }
  const OIIO::ImageSpec& spec = in->spec();
  FileSpec& s = *out;
  s.width = spec.width;
  s.height = spec.height;
  s.depth = spec.depth;
  s.nchannels = spec.nchannels;
  s.deep = spec.deep;
  s.pixel_bytes = spec.pixel_bytes(true);
  s.alpha_channel = spec.alpha_channel;
  s.channel_names = spec.channelnames;
  s.meta.clear();
  for (const auto& p : spec.extra_attribs) s.meta[p.name().string()] = p.get_string();
  return new Reader{std::move(in)};
} catch (const std::exception& e) {
  *error = e.what();
  return nullptr;
}

bool read_pixels(Reader* r, float* out, std::string* error) noexcept try {
  OIIO::ImageInput& in = *r->in;
  const OIIO::ImageSpec& spec = in.spec();
  bool ok;
  if (spec.tile_width == 0 && spec.channelformats.empty() && spec.depth <= 1) {
    // Scanlines of one pixel type: read them natively and convert here. (read_image would
    // allocate a 64 MB conversion buffer per call, whatever the image's size.)
    std::vector<unsigned char> native(size_t(spec.image_bytes(true)));
    ok = in.read_native_scanlines(0, 0, spec.y, spec.y + spec.height, spec.z, 0, spec.nchannels, native.data()) &&
         OIIO::convert_image(spec.nchannels, spec.width, spec.height, 1, native.data(), spec.format, OIIO::AutoStride,
                             OIIO::AutoStride, OIIO::AutoStride, out, OIIO::TypeDesc::FLOAT, OIIO::AutoStride,
                             OIIO::AutoStride, OIIO::AutoStride);
  } else {
    ok = in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out);
  }
  if (!ok) *error = in.geterror();
  return ok;
} catch (const std::exception& e) {
  *error = e.what();
  return false;
}

void close_file(Reader* r) noexcept {
  if (!r) return;
  try {
    r->in->close();
  } catch (...) {  // closing a reader has nothing left to report
  }
  delete r;
}

bool write_file(const WriteRequest& q, std::string* error) noexcept try {
  OIIO::ImageSpec spec(q.width, q.height, q.nchannels, oiio_type(q.stored));
  if (!q.channel_names.empty()) spec.channelnames = q.channel_names;
  spec.alpha_channel = q.alpha_channel;
  if (!q.compression.empty()) spec.attribute("compression", q.compression);
  for (const auto& [k, v] : q.meta) spec.attribute(k, v);
  auto out = OIIO::ImageOutput::create(q.path);
  if (!out) {
    *error = "cannot create an image writer: " + OIIO::geterror();
    return false;
  }
  if (!out->open(q.path, spec)) {
    *error = "cannot open for writing: " + out->geterror();
    return false;
  }
  if (!out->write_image(oiio_type(q.given), q.data)) {
    *error = "write failed: " + out->geterror();
    out->close();
    return false;
  }
  if (!out->close()) {
    *error = "close failed: " + out->geterror();
    return false;
  }
  return true;
} catch (const std::exception& e) {
  *error = e.what();
  return false;
}

const Module kModule{kAbiVersion, open_file, read_pixels, close_file, write_file};

}  // namespace

}  // namespace facet::render::image_io

extern "C" __attribute__((visibility("default"))) const facet::render::image_io::Module* facet_image_io_module() {
  return &facet::render::image_io::kModule;
}
