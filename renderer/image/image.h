// Float RGB(A) images and their files, through OpenImageIO: linear OpenEXR with metadata
// (spp, time, scene, ...) and tone-mapped 8-bit sRGB PNG. Every write goes to a temporary
// file in the same folder and is renamed into place, so no half-written image is ever left.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace facet::render {

/// Row-major, top row first, interleaved channels (3 = RGB, 4 = RGBA).
struct Image {
  int width = 0, height = 0, channels = 3;
  std::vector<float> pixels;

  Image() = default;
  Image(int w, int h, int c = 3) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.f) {}
  float* at(int x, int y) { return &pixels[(size_t(y) * width + x) * channels]; }
  const float* at(int x, int y) const { return &pixels[(size_t(y) * width + x) * channels]; }
  size_t pixel_count() const { return size_t(width) * height; }
};

/// String metadata written into the EXR header ("facet:spp" = "64", ...).
using ImageMetadata = std::map<std::string, std::string>;

/// Linear EXR (half or float channels) with metadata. Throws facet::Error naming the path.
/// Load the image module (libfacet_image_io.so, image_io_module.h) now: commands that will
/// write images call it first, so a missing module fails before hours of rendering, not
/// after. Throws facet::Error naming every path tried.
void require_image_io();

void write_exr(const std::string& path, const Image& image, const ImageMetadata& meta = {},
               bool half = false);
/// 8-bit sRGB PNG: linear values × 2^exposure, then the sRGB transfer curve, clamped to [0,1].
/// A 4th channel, if present, is written as alpha.
void write_png_srgb(const std::string& path, const Image& image, float exposure = 0.f);
/// 8-bit PNG of values already in display space [0,1] (figures, heatmaps): no tone mapping.
void write_png_display(const std::string& path, const Image& image);
/// What facet reads, checked in the header before a pixel is decoded (a forged header must not
/// make a reader allocate or loop for minutes): at most kMaxImageSide pixels a side and
/// kMaxImagePixels in all, 1 to kMaxImageChannels channels, a flat (not volume) image, and a
/// file at least 1/kMaxCompressionRatio of its pixel bytes (no real compression — zip,
/// PIZ, B44, DWA, PNG's deflate — comes near it). Errors name the file and the number.
inline constexpr int64_t kMaxImageSide = 65536;
inline constexpr int64_t kMaxImagePixels = int64_t(1) << 28;  // 268 M: 16384 × 16384, the largest film
inline constexpr int kMaxImageChannels = 64;
inline constexpr int64_t kMaxCompressionRatio = 2048;

/// An OpenEXR file's data window (width, height) and channel count from its first header, read
/// before OpenEXR sees the file (the guard behind the limits above): the whole header walked
/// however long it is. False if the file is not an EXR or its header cannot be walked.
bool exr_data_window(const std::string& path, int64_t& width, int64_t& height, int& channels);

/// Read any image OpenImageIO reads as float RGB (or RGBA if it has alpha), with its metadata.
/// Of a layered EXR (below) this is the unnamed layer: OpenImageIO lists R, G, B first.
/// An image of fewer than `min_channels` channels is refused (naming the file and its
/// channels); otherwise 1 or 2 channels are repeated into RGB.
Image read_image(const std::string& path, ImageMetadata* meta = nullptr, int min_channels = 1);

/// An image file's size, channel names and metadata, without decoding its pixels.
struct ImageHeader {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  ImageMetadata meta;
};
ImageHeader read_image_header(const std::string& path);

/// One layer of a multi-layer EXR, in OpenEXR's channel naming: name "" is the plain R, G, B
/// channels, name "variance" the channels variance.R, variance.G, variance.B. `channels` names
/// the image's channels in order, one letter each ("Y" with name "variance": variance.Y).
struct ExrLayer {
  std::string name;
  const Image* image = nullptr;  ///< channels.size() channels, every layer the same size
  std::string channels = "RGB";
};
/// Float EXR with several layers and metadata (temporary + rename, like write_exr).
void write_exr_layers(const std::string& path, const std::vector<ExrLayer>& layers, const ImageMetadata& meta = {});
/// The named RGB layers of an EXR, found by channel name, in the order asked, with the file's
/// metadata. Throws facet::Error naming the path and the first channel it lacks.
std::vector<Image> read_exr_layers(const std::string& path, const std::vector<std::string>& layers,
                                   ImageMetadata* meta = nullptr);
/// The general form: layers with the given channel letters; an `optional` layer the file lacks
/// comes back as an empty Image (width 0).
struct ExrLayerRequest {
  std::string name;
  std::string channels = "RGB";
  bool optional = false;
};
std::vector<Image> read_exr_channels(const std::string& path, const std::vector<ExrLayerRequest>& layers,
                                     ImageMetadata* meta = nullptr);

/// sRGB transfer function (linear → display) for one value in [0, 1].
float srgb_encode(float linear);
/// Rec. 709 / sRGB luminance weights of linear R, G, B.
inline constexpr double kLuminanceWeights[3] = {0.2126, 0.7152, 0.0722};
/// Rec. 709 / sRGB luminance of linear RGB.
inline float luminance(const float* rgb) { return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2]; }
/// The same in double, of anything indexable by 0, 1, 2.
template <class Rgb3>
double luminance_of(const Rgb3& rgb) {
  return kLuminanceWeights[0] * double(rgb[0]) + kLuminanceWeights[1] * double(rgb[1]) +
         kLuminanceWeights[2] * double(rgb[2]);
}

}  // namespace facet::render
