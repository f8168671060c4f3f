// Image files through OpenImageIO (see image.h).
#include "renderer/image/image.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"

namespace facet::render {

namespace {

void write_with_oiio(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                     const void* data) {
  std::string tmp = temp_sibling(path);
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) fail(path, ": cannot create an image writer: ", OIIO::geterror());
  if (!out->open(tmp, spec)) fail(path, ": cannot open for writing: ", out->geterror());
  if (!out->write_image(type, data)) {
    std::string err = out->geterror();
    out->close();
    std::remove(tmp.c_str());
    fail(path, ": write failed: ", err);
  }
  if (!out->close()) {
    std::remove(tmp.c_str());
    fail(path, ": close failed: ", out->geterror());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail(path, ": cannot move the written image into place: ", ec.message());
  }
}

void check_image(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 || (image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != image.pixel_count() * image.channels)
    fail(path, ": refusing to write an image of inconsistent size");
}

}  // namespace

float srgb_encode(float v) {
  if (!(v > 0.f)) return 0.f;
  if (v >= 1.f) return 1.f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

void write_exr(const std::string& path, const Image& image, const ImageMetadata& meta, bool half) {
  check_image(path, image);
  OIIO::ImageSpec spec(image.width, image.height, image.channels,
                       half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  if (image.channels == 4) spec.alpha_channel = 3;
  spec.attribute("compression", "zip");
  for (const auto& [k, v] : meta) spec.attribute(k, v);
  write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, image.pixels.data());
}

static void write_png_bytes(const std::string& path, const Image& image, bool tonemap, float exposure) {
  check_image(path, image);
  float scale = std::exp2(exposure);
  std::vector<unsigned char> bytes(image.pixels.size());
  for (size_t i = 0; i < image.pixel_count(); ++i)
    for (int c = 0; c < image.channels; ++c) {
      float v = image.pixels[i * image.channels + c];
      if (c < 3) v = tonemap ? srgb_encode(v * scale) : std::clamp(v, 0.f, 1.f);
      else v = std::clamp(v, 0.f, 1.f);
      if (!std::isfinite(v)) v = 0.f;
      bytes[i * image.channels + c] = static_cast<unsigned char>(std::lround(v * 255.f));
    }
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
  if (image.channels == 4) spec.alpha_channel = 3;
  write_with_oiio(path, spec, OIIO::TypeDesc::UINT8, bytes.data());
}

void write_png_srgb(const std::string& path, const Image& image, float exposure) {
  write_png_bytes(path, image, true, exposure);
}

void write_png_display(const std::string& path, const Image& image) {
  write_png_bytes(path, image, false, 0.f);
}

Image read_image(const std::string& path, ImageMetadata* meta) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(path, ": cannot read image: ", OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      int64_t(spec.width) * spec.height > (int64_t(1) << 28))
    fail(path, ": unsupported image size ", spec.width, "x", spec.height);
  int src_channels = spec.nchannels;
  std::vector<float> raw(size_t(spec.width) * spec.height * src_channels);
  if (!in->read_image(0, 0, 0, src_channels, OIIO::TypeDesc::FLOAT, raw.data()))
    fail(path, ": cannot decode image: ", in->geterror());
  if (meta)
    for (const auto& p : spec.extra_attribs) (*meta)[p.name().string()] = p.get_string();
  in->close();
  bool alpha = spec.alpha_channel >= 0 && src_channels >= 4;
  Image img(spec.width, spec.height, alpha ? 4 : 3);
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    const float* s = &raw[i * src_channels];
    float* d = &img.pixels[i * img.channels];
    for (int c = 0; c < 3; ++c) d[c] = s[std::min(c, src_channels - 1)];
    if (alpha) d[3] = s[spec.alpha_channel];
  }
  return img;
}

}  // namespace facet::render
