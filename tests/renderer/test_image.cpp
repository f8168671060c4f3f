// Image files: EXR round trip keeps values and metadata; PNG writes; no temporary file is
// left behind; unreadable files are errors naming the path; an image too large for the memory
// there is is refused before its pixels are read; the EXR size guard walks the whole header.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "brdf/util/error.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::render;

TEST_CASE("EXR round trip keeps float values and metadata") {
  std::string dir = test::scratch_dir("image");
  Image img(7, 5, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.001f * i * i + 1e-5f;
  write_exr(dir + "/a.exr", img, {{"facet:spp", "64"}});
  ImageMetadata meta;
  Image back = read_image(dir + "/a.exr", &meta);
  REQUIRE(back.width == 7);
  REQUIRE(back.height == 5);
  for (size_t i = 0; i < img.pixels.size(); ++i) CHECK(back.pixels[i] == img.pixels[i]);
  CHECK(meta["facet:spp"] == "64");
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);  // no temporary left behind
}

TEST_CASE("PNG output is sRGB-encoded and clamped") {
  std::string dir = test::scratch_dir("image_png");
  Image img(2, 1, 3);
  img.at(0, 0)[0] = img.at(0, 0)[1] = img.at(0, 0)[2] = 0.214f;  // sRGB ≈ 0.5
  img.at(1, 0)[0] = 5.f;
  write_png_srgb(dir + "/a.png", img);
  Image back = read_image(dir + "/a.png");
  CHECK(back.at(0, 0)[0] == Approx(0.5f).margin(1.5f / 255));
  CHECK(back.at(1, 0)[0] == Approx(1.f));
  CHECK_THROWS_AS(read_image(dir + "/missing.exr"), Error);
}

TEST_CASE("reading a legal image too large for the memory there is is refused naming the file and the sizes") {
  std::string dir = test::scratch_dir("image_memory");
  Image img(64, 64, 3);
  write_exr(dir + "/a.exr", img);
  setenv("FACET_MEMORY_LIMIT", "50K", 1);
  std::string msg = "(no error)";
  try {
    read_image(dir + "/a.exr");
  } catch (const Error& e) {
    msg = e.what();
  }
  unsetenv("FACET_MEMORY_LIMIT");
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains(dir + "/a.exr") && Catch::Contains("64x64 pixels of 3 channels") &&
                      Catch::Contains("needs 115 kB") && Catch::Contains("50 kB is available"));
  CHECK(read_image(dir + "/a.exr").width == 64);  // without the limit
}

namespace {
std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST_CASE("the EXR size guard walks the whole header: a forged window behind a 70 KB attribute is seen") {
  std::string dir = test::scratch_dir("image_exr_long_header");
  Image img(3, 2, 3);
  write_exr(dir + "/a.exr", img);
  std::string bytes = file_bytes(dir + "/a.exr");
  int64_t w = 0, h = 0;
  int channels = 0;
  REQUIRE(exr_data_window(dir + "/a.exr", w, h, channels));
  CHECK(w == 3);
  CHECK(h == 2);
  CHECK(channels == 3);
  // A 70 000-byte string attribute first in the header (after magic and version), and the
  // window, now beyond the first 64 KiB, forged to 60001 x 60001 (3.6 G pixels).
  const std::string tag("dataWindow\0box2i\0", 17);
  size_t at = bytes.find(tag);
  REQUIRE(at != std::string::npos);
  int32_t box[4] = {0, 0, 60000, 60000};
  std::memcpy(&bytes[at + tag.size() + 4], box, sizeof box);
  const int32_t long_size = 70000;
  std::string attr = std::string("aLongComment\0string\0", 20) + std::string(reinterpret_cast<const char*>(&long_size), 4) +
                     std::string(size_t(long_size), 'x');
  bytes.insert(8, attr);
  const std::string forged = dir + "/forged.exr";
  { std::ofstream(forged, std::ios::binary) << bytes; }
  REQUIRE(bytes.find(tag) > (1u << 16));
  REQUIRE(exr_data_window(forged, w, h, channels));
  CHECK(w == 60001);
  CHECK(h == 60001);
  CHECK(channels == 3);
  // ... so the guard refuses it before OpenEXR sizes anything by it.
  CHECK_THROWS_WITH(read_image_header(forged), Catch::Contains(forged) && Catch::Contains("60001x60001") &&
                                                   Catch::Contains("outside what facet reads"));
  // An attribute size beyond the file, or a header cut short: not walked (OpenEXR reports).
  std::string cut = bytes.substr(0, 8 + 20 + 4 + 1000);
  { std::ofstream(forged, std::ios::binary | std::ios::trunc) << cut; }
  CHECK_FALSE(exr_data_window(forged, w, h, channels));
}
