// The seam between facet's image functions (image.h, no OpenImageIO) and the image module,
// libfacet_image_io.so (renderer/image/oiio/image_io_oiio.cpp), the one place that calls
// OpenImageIO. The module is loaded with dlopen on the first image read or write, so that a
// command that touches no image (facet --help, info, eval, fit, measure) never maps
// OpenImageIO and its ~250 dependent libraries. Both sides are built by this project with one
// compiler and one libstdc++, so the table passes C++ types; no exception crosses it: each
// entry catches what OpenImageIO throws and returns false with the message in `error`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/image/image.h"

namespace facet::render::image_io {

/// Raised whenever the table's layout or meaning changes: a stale module is refused.
inline constexpr int kAbiVersion = 1;

/// The module's file name; image_io_module.cpp says where it is looked for.
inline constexpr const char* kModuleFileName = "libfacet_image_io.so";

enum class PixelType { uint8, half, float32 };

/// What an image file's first subimage holds, from its header.
struct FileSpec {
  int width = 0, height = 0, depth = 1, nchannels = 0;
  bool deep = false;
  uint64_t pixel_bytes = 0;  ///< bytes of one pixel, all channels, as stored natively
  int alpha_channel = -1;
  std::vector<std::string> channel_names;
  ImageMetadata meta;
};

/// One image to write to `path` (a temporary: the caller renames it into place).
struct WriteRequest {
  std::string path;
  int width = 0, height = 0, nchannels = 0;
  std::vector<std::string> channel_names;  ///< empty: the format's default names (R, G, B, A)
  int alpha_channel = -1;
  PixelType stored = PixelType::float32;  ///< in the file
  PixelType given = PixelType::float32;   ///< of `data`, interleaved, top row first
  std::string compression;                ///< "" for the format's default
  ImageMetadata meta;
  const void* data = nullptr;
};

struct Reader;  ///< an open image file, owned by the module

struct Module {
  int abi_version = 0;
  /// Open `path` with the reader its extension names (no fallback to every other reader; if
  /// no reader claims the extension, the one that recognises the content) and fill `spec`.
  /// Null on failure, with what went wrong in `error` (without the path).
  Reader* (*open)(const char* path, FileSpec* spec, std::string* error) noexcept;
  /// Decode every channel of the open image as float into `out` (width·height·nchannels).
  bool (*read_pixels)(Reader* reader, float* out, std::string* error) noexcept;
  void (*close)(Reader* reader) noexcept;
  /// Write one image; on failure `error` says which step failed ("cannot open for writing: …").
  bool (*write)(const WriteRequest& request, std::string* error) noexcept;
};

/// The module's table, loaded on first use (thread-safe); throws facet::Error naming every
/// path tried and dlerror() if the module cannot be loaded or is of another ABI version.
const Module& module();

}  // namespace facet::render::image_io

/// The module's one exported symbol (extern "C", so dlsym finds it by this name).
extern "C" const facet::render::image_io::Module* facet_image_io_module();
