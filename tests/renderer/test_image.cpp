// Image files: EXR round trip keeps values and metadata; PNG writes; no temporary file is
// left behind; unreadable files are errors naming the path; an image too large for the memory
// there is is refused before its pixels are read.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>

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
