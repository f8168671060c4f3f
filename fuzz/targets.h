// The fuzz targets, one per parser, as plain functions: fuzz/main_libfuzzer.cpp wraps one of
// them as LLVMFuzzerTestOneInput (the clang build, FACET_FUZZ=ON), and the default test suite
// (tests/fuzz/) replays every seed and every saved crash input through all of them with the
// normal build. A target writes the input where the parser reads it (a temporary file for
// the parsers that take a path), calls the parser and a little of what uses its result, and
// returns 0. A facet::Error is the clean refusal the parser owes bad input and is swallowed;
// anything else — another exception, a sanitizer report, a crash, a hang — is a finding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace facet::fuzz {

int fuzz_rgl(const uint8_t* data, size_t size);    // RGL tensor file → RglBrdf (brdf/rgl/)
int fuzz_merl(const uint8_t* data, size_t size);   // MERL .binary (brdf/merl/)
int fuzz_merl_reduced(const uint8_t* data, size_t size);  // the MERL parser on a reduced table (merl_table.h)
/// The reduced table's dimensions (θh, θd, φd bins): its files are 12 + 3·2·4·3·8 = 588 bytes.
inline constexpr int kMerlReducedDims[3] = {3, 2, 4};
int fuzz_fbrdf(const uint8_t* data, size_t size);  // .fbrdf (compress/fbrdf_file.h)
int fuzz_scene(const uint8_t* data, size_t size);  // scene JSON (renderer/scene/)
int fuzz_obj(const uint8_t* data, size_t size);    // Wavefront OBJ (renderer/geometry/)
int fuzz_exr(const uint8_t* data, size_t size);    // EXR headers and pixels as compare/merge read them
int fuzz_exr_header(const uint8_t* data, size_t size);  // the EXR header walk alone (image.cpp's guard)

struct Target {
  const char* name;
  int (*run)(const uint8_t*, size_t);
};
inline constexpr Target kTargets[] = {{"rgl", fuzz_rgl},     {"merl", fuzz_merl}, {"merl_reduced", fuzz_merl_reduced},
                                      {"fbrdf", fuzz_fbrdf}, {"scene", fuzz_scene}, {"obj", fuzz_obj},
                                      {"exr", fuzz_exr},     {"exr_header", fuzz_exr_header}};

}  // namespace facet::fuzz
