// Image files (see image.h): single- and multi-layer float EXR (OpenEXR channel names "R",
// "variance.R", ...), 8-bit PNG, and reading any format OpenImageIO knows. This file holds
// what facet decides (size limits, channels, tone mapping, temporary-then-rename writes); the
// files themselves are opened, decoded and written by the image module, loaded on first use
// (image_io_module.h), so that OpenImageIO is mapped only by processes that touch images.
#include "renderer/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "brdf/util/memory.h"
#include "renderer/image/image_io_module.h"

namespace facet::render {

namespace {

// Write through the image module to a temporary beside `path`, then rename it into place.
void write_atomic(const std::string& path, image_io::WriteRequest request) {
  const image_io::Module& io = image_io::module();
  request.path = temp_sibling(path);
  std::string err;
  if (!io.write(request, &err)) {
    std::remove(request.path.c_str());
    fail(path, ": ", err);
  }
  std::error_code ec;
  std::filesystem::rename(request.path, path, ec);
  if (ec) {
    std::remove(request.path.c_str());
    fail(path, ": cannot move the written image into place: ", ec.message());
  }
}

void check_image(const std::string& path, const Image& image, bool any_channels = false) {
  if (image.width <= 0 || image.height <= 0 ||
      (any_channels ? image.channels < 1 : image.channels != 3 && image.channels != 4) ||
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
  image_io::WriteRequest q;
  q.width = image.width;
  q.height = image.height;
  q.nchannels = image.channels;
  q.alpha_channel = image.channels == 4 ? 3 : -1;
  q.stored = half ? image_io::PixelType::half : image_io::PixelType::float32;
  q.compression = "zip";
  q.meta = meta;
  q.data = image.pixels.data();
  write_atomic(path, std::move(q));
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
  image_io::WriteRequest q;
  q.width = image.width;
  q.height = image.height;
  q.nchannels = image.channels;
  q.alpha_channel = image.channels == 4 ? 3 : -1;
  q.stored = q.given = image_io::PixelType::uint8;
  q.data = bytes.data();
  write_atomic(path, std::move(q));
}

void write_png_srgb(const std::string& path, const Image& image, float exposure) {
  write_png_bytes(path, image, true, exposure);
}

void write_png_display(const std::string& path, const Image& image) {
  write_png_bytes(path, image, false, 0.f);
}

namespace {

// An OpenEXR file's data window and channel count, read from its first header (OpenEXR 2.0
// file layout: magic 76 2f 31 01, version, then attributes "name\0type\0" int32 size, value,
// up to an empty name), so that the size limits of check_size apply before OpenEXR itself
// allocates anything for the header (its line buffers and compressors are sized by the data
// window). The whole header is walked, however long (many channels, large metadata): read in
// steps through stdio's buffer, attribute values skipped but for the window and the channel
// list, nothing allocated by a size the file gives. Returns false if the file is not an EXR or
// the header cannot be walked (OpenEXR then reports what is wrong).
bool exr_window(const std::string& path, int64_t& w, int64_t& h, int& channels) {
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  uint64_t p = 0;  // the position in the file
  auto bytes = [&](void* out, size_t n) {
    if (std::fread(out, 1, n, f) != n) throw 0;
    p += n;
  };
  auto cstr = [&]() -> std::string {  // a name or type: at most 255 bytes and its NUL
    std::string s;
    for (int c; (c = std::fgetc(f)) != 0;) {
      if (c == EOF || s.size() >= 255) throw 0;
      s += char(c);
    }
    p += s.size() + 1;
    return s;
  };
  auto i32 = [&]() -> int64_t {
    int32_t v;
    bytes(&v, 4);
    return v;
  };
  unsigned char magic[8];
  try {
    bytes(magic, 8);
  } catch (int) {
    return false;
  }
  if (magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01) return false;
  bool have_window = false;
  channels = 0;
  try {
    while (true) {
      std::string name = cstr();
      if (name.empty()) break;
      std::string type = cstr();
      int64_t size = i32();
      if (size < 0 || uint64_t(size) > file_bytes - std::min(p, file_bytes)) return false;
      const uint64_t end = p + uint64_t(size);
      if (name == "dataWindow" && type == "box2i" && size == 16) {
        int64_t x0 = i32(), y0 = i32(), x1 = i32(), y1 = i32();
        w = x1 - x0 + 1;
        h = y1 - y0 + 1;
        have_window = true;
      } else if (name == "channels" && type == "chlist") {
        while (p < end) {  // name\0 + 16 bytes each, up to an empty name
          if (cstr().empty()) break;
          unsigned char rest[16];
          bytes(rest, 16);
          ++channels;
        }
      }
      if (p > end) return false;
      if (p < end && std::fseek(f, long(end - p), SEEK_CUR) != 0) return false;
      p = end;
    }
  } catch (int) {
    return false;
  }
  return have_window;
}

}  // namespace

bool exr_data_window(const std::string& path, int64_t& width, int64_t& height, int& channels) {
  return exr_window(path, width, height, channels);
}

namespace {

// The size limits of read_image_header (see image.h) on a width, height and channel count.
// bytes_per_pixel: of all channels together, as stored before compression.
void check_dimensions(const std::string& path, int64_t w, int64_t h, int64_t n, uint64_t bytes_per_pixel) {
  // Each side first: w · h of two 32-bit sides could overflow (a fuzzer found it).
  if (w <= 0 || h <= 0 || w > kMaxImageSide || h > kMaxImageSide || w * h > kMaxImagePixels)
    fail(path, ": image size ", w, "x", h, " is outside what facet reads (1 to ", kMaxImageSide,
         " pixels a side, at most ", kMaxImagePixels, " pixels)");
  if (n <= 0 || n > kMaxImageChannels) fail(path, ": ", n, " channels; expected 1 to ", kMaxImageChannels);
  const uint64_t pixel_bytes = uint64_t(w * h) * bytes_per_pixel;
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (!ec && file_bytes * uint64_t(kMaxCompressionRatio) < pixel_bytes)
    fail(path, ": the header claims ", w, "x", h, " pixels of ", n, " channels (", pixel_bytes,
         " bytes) in a file of ", file_bytes, " bytes, more than ", kMaxCompressionRatio,
         ":1 compression: a corrupt or forged header");
}

void check_size(const std::string& path, const image_io::FileSpec& spec) {
  const int64_t w = spec.width, h = spec.height;
  if (spec.depth > 1) fail(path, ": a volume image (depth ", spec.depth, "); expected a flat image");
  if (spec.deep) fail(path, ": a deep image; expected a flat image");
  check_dimensions(path, w, h, spec.nchannels, std::max<uint64_t>(1, spec.pixel_bytes));
}

// An open image file of the module, closed when it goes out of scope.
class OpenImage {
 public:
  // The reader the file name's extension names, opened; no fallback to every other format
  // reader on failure (OpenImageIO's open() tries them all, each allocating, so that one bad
  // file costs ~0.1 s), and the error is that reader's. The EXR header's size is checked
  // before OpenImageIO sees the file, the spec's before any pixel is decoded.
  explicit OpenImage(const std::string& path) : io_(image_io::module()), path_(path) {
    int64_t w = 0, h = 0;
    int channels = 0;
    if (exr_window(path, w, h, channels))  // at least 2 bytes (half) per channel value
      check_dimensions(path, w, h, std::max(channels, 1), 2 * uint64_t(std::max(channels, 1)));
    std::string err;
    reader_ = io_.open(path.c_str(), &spec_, &err);
    if (!reader_) fail(path, ": cannot read image: ", err);
    try {
      check_size(path, spec_);
    } catch (...) {  // the destructor of a half-constructed object does not run
      io_.close(reader_);
      throw;
    }
  }
  ~OpenImage() { io_.close(reader_); }
  OpenImage(const OpenImage&) = delete;
  OpenImage& operator=(const OpenImage&) = delete;

  const image_io::FileSpec& spec() const { return spec_; }
  /// Every channel as float, interleaved.
  std::vector<float> pixels() {
    // Legal but large: the channels as read and the RGB(A) image made of them must fit.
    const uint64_t px = uint64_t(spec_.width) * uint64_t(spec_.height);
    require_memory(px * (uint64_t(spec_.nchannels) + 4) * sizeof(float),
                   str(path_, ": reading its ", spec_.width, "x", spec_.height, " pixels of ", spec_.nchannels,
                       " channels"));
    std::vector<float> raw(size_t(spec_.width) * spec_.height * spec_.nchannels);
    std::string err;
    if (!io_.read_pixels(reader_, raw.data(), &err)) fail(path_, ": cannot decode image: ", err);
    return raw;
  }

 private:
  const image_io::Module& io_;
  std::string path_;
  image_io::FileSpec spec_;
  image_io::Reader* reader_ = nullptr;
};

std::string layer_channel(const std::string& layer, char c) {
  return layer.empty() ? std::string(1, c) : layer + "." + c;
}

/// Open an image, check its size, decode every channel as float and collect the metadata.
std::vector<float> read_all_channels(const std::string& path, image_io::FileSpec& spec, ImageMetadata* meta) {
  OpenImage in(path);
  spec = in.spec();
  std::vector<float> raw = in.pixels();
  if (meta)
    for (const auto& [k, v] : spec.meta) (*meta)[k] = v;
  return raw;
}

}  // namespace

ImageHeader read_image_header(const std::string& path) {
  OpenImage in(path);
  ImageHeader h;
  h.width = in.spec().width;
  h.height = in.spec().height;
  h.channels = in.spec().channel_names;
  h.meta = in.spec().meta;
  return h;
}

void write_exr_layers(const std::string& path, const std::vector<ExrLayer>& layers, const ImageMetadata& meta) {
  if (layers.empty() || !layers[0].image) fail(path, ": no image layers to write");
  const Image& first = *layers[0].image;
  int n = 0;
  for (const auto& l : layers) {
    if (!l.image || l.channels.empty() || l.image->channels != int(l.channels.size()) ||
        l.image->width != first.width || l.image->height != first.height)
      fail(path, ": layer '", l.name, "' is not a ", l.channels.size(), "-channel image of the first layer's size");
    check_image(path, *l.image, true);
    n += int(l.channels.size());
  }
  image_io::WriteRequest q;
  q.width = first.width;
  q.height = first.height;
  q.nchannels = n;
  q.alpha_channel = -1;  // no channel is alpha (OpenImageIO would take the 4th)
  for (const auto& l : layers)
    for (char c : l.channels) q.channel_names.push_back(layer_channel(l.name, c));
  q.compression = "zip";
  q.meta = meta;
  std::vector<float> data(first.pixel_count() * n);
  for (size_t p = 0; p < first.pixel_count(); ++p) {
    size_t o = p * n;
    for (const auto& l : layers)
      for (int c = 0; c < l.image->channels; ++c) data[o++] = l.image->pixels[p * l.image->channels + c];
  }
  q.data = data.data();
  write_atomic(path, std::move(q));
}

std::vector<Image> read_exr_channels(const std::string& path, const std::vector<ExrLayerRequest>& layers,
                                     ImageMetadata* meta) {
  image_io::FileSpec spec;
  std::vector<float> raw = read_all_channels(path, spec, meta);
  std::vector<Image> out;
  for (const auto& layer : layers) {
    std::vector<int> index;
    for (char c : layer.channels) {
      std::string name = layer_channel(layer.name, c);
      auto it = std::find(spec.channel_names.begin(), spec.channel_names.end(), name);
      if (it == spec.channel_names.end()) {
        if (layer.optional) break;
        fail(path, ": no channel ", name, layer.name.empty() ? "" : str(" (layer '", layer.name, "')"));
      }
      index.push_back(int(it - spec.channel_names.begin()));
    }
    if (index.size() < layer.channels.size()) {  // an optional layer the file lacks
      out.emplace_back();
      continue;
    }
    const int k = int(index.size());
    Image img(spec.width, spec.height, k);
    for (size_t p = 0; p < img.pixel_count(); ++p)
      for (int c = 0; c < k; ++c) img.pixels[p * k + c] = raw[p * spec.nchannels + index[c]];
    out.push_back(std::move(img));
  }
  return out;
}

std::vector<Image> read_exr_layers(const std::string& path, const std::vector<std::string>& layers,
                                   ImageMetadata* meta) {
  std::vector<ExrLayerRequest> req;
  for (const auto& l : layers) req.push_back({l});
  return read_exr_channels(path, req, meta);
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
  image_io::FileSpec spec;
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

void require_image_io() { (void)image_io::module(); }

}  // namespace facet::render
