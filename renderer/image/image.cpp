// Image files through OpenImageIO (see image.h): single- and multi-layer float EXR (OpenEXR
// channel names "R", "variance.R", ...), 8-bit PNG, and reading any format OIIO knows.
#include "renderer/image/image.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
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

namespace {

void check_size(const std::string& path, const OIIO::ImageSpec& spec) {
  const int64_t w = spec.width, h = spec.height, n = spec.nchannels;
  if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
    fail(path, ": image size ", w, "x", h, " is outside what facet reads (1 to ", kMaxImageSide,
         " pixels a side, at most ", kMaxImagePixels, " pixels)");
  if (spec.depth > 1) fail(path, ": a volume image (depth ", spec.depth, "); expected a flat image");
  if (n <= 0 || n > kMaxImageChannels)
    fail(path, ": ", n, " channels; expected 1 to ", kMaxImageChannels);
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  const uint64_t pixel_bytes = uint64_t(w * h) * std::max<uint64_t>(1, spec.pixel_bytes(true));
  if (!ec && file_bytes * uint64_t(kMaxCompressionRatio) < pixel_bytes)
    fail(path, ": the header claims ", w, "x", h, " pixels of ", n, " channels (", pixel_bytes,
         " bytes) in a file of ", file_bytes, " bytes, more than ", kMaxCompressionRatio,
         ":1 compression: a corrupt or forged header");
}

void copy_metadata(const OIIO::ImageSpec& spec, ImageMetadata* meta) {
  if (meta)
    for (const auto& p : spec.extra_attribs) (*meta)[p.name().string()] = p.get_string();
}

std::string layer_channel(const std::string& layer, char c) {
  return layer.empty() ? std::string(1, c) : layer + "." + c;
}

/// Open an image, check its size, decode every channel as float and collect the metadata.
std::vector<float> read_all_channels(const std::string& path, OIIO::ImageSpec& spec, ImageMetadata* meta) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(path, ": cannot read image: ", OIIO::geterror());
  spec = in->spec();
  check_size(path, spec);
  std::vector<float> raw(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, raw.data()))
    fail(path, ": cannot decode image: ", in->geterror());
  copy_metadata(spec, meta);
  in->close();
  return raw;
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) fail(path, ": cannot read image: ", OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  check_size(path, spec);
  ImageHeader h;
  h.width = spec.width;
  h.height = spec.height;
  h.channels = spec.channelnames;
  copy_metadata(spec, &h.meta);
  in->close();
  return h;
}

void write_exr_layers(const std::string& path, const std::vector<ExrLayer>& layers, const ImageMetadata& meta) {
  if (layers.empty() || !layers[0].image) fail(path, ": no image layers to write");
  const Image& first = *layers[0].image;
  for (const auto& l : layers) {
    if (!l.image || l.image->channels != 3 || l.image->width != first.width || l.image->height != first.height)
      fail(path, ": layer '", l.name, "' is not an RGB image of the first layer's size");
    check_image(path, *l.image);
  }
  const int n = int(layers.size()) * 3;
  OIIO::ImageSpec spec(first.width, first.height, n, OIIO::TypeDesc::FLOAT);
  spec.channelnames.clear();
  spec.alpha_channel = -1;  // no channel is alpha (OIIO would take the 4th)
  for (const auto& l : layers)
    for (char c : {'R', 'G', 'B'}) spec.channelnames.push_back(layer_channel(l.name, c));
  spec.attribute("compression", "zip");
  for (const auto& [k, v] : meta) spec.attribute(k, v);
  std::vector<float> data(first.pixel_count() * n);
  for (size_t p = 0; p < first.pixel_count(); ++p)
    for (size_t l = 0; l < layers.size(); ++l)
      for (int c = 0; c < 3; ++c) data[p * n + l * 3 + c] = layers[l].image->pixels[p * 3 + c];
  write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, data.data());
}

std::vector<Image> read_exr_layers(const std::string& path, const std::vector<std::string>& layers,
                                   ImageMetadata* meta) {
  OIIO::ImageSpec spec;
  std::vector<float> raw = read_all_channels(path, spec, meta);
  std::vector<Image> out;
  for (const auto& layer : layers) {
    int index[3];
    for (int c = 0; c < 3; ++c) {
      std::string name = layer_channel(layer, "RGB"[c]);
      auto it = std::find(spec.channelnames.begin(), spec.channelnames.end(), name);
      if (it == spec.channelnames.end())
        fail(path, ": no channel ", name, layer.empty() ? "" : str(" (layer '", layer, "')"));
      index[c] = int(it - spec.channelnames.begin());
    }
    Image img(spec.width, spec.height, 3);
    for (size_t p = 0; p < img.pixel_count(); ++p)
      for (int c = 0; c < 3; ++c) img.pixels[p * 3 + c] = raw[p * spec.nchannels + index[c]];
    out.push_back(std::move(img));
  }
  return out;
}

Image read_image(const std::string& path, ImageMetadata* meta, int min_channels) {
  if (min_channels > 1) {
    ImageHeader h = read_image_header(path);
    if (int(h.channels.size()) < min_channels) {
      std::string names;
      for (const auto& c : h.channels) names += (names.empty() ? "" : ", ") + c;
      fail(path, ": ", h.channels.size(), h.channels.size() == 1 ? " channel (" : " channels (", names,
           "); expected at least ", min_channels, min_channels == 3 ? " (R, G, B)" : "");
    }
  }
  OIIO::ImageSpec spec;
  std::vector<float> raw = read_all_channels(path, spec, meta);
  int src_channels = spec.nchannels;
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
