// MERL .binary files: write → read round trip from an analytic model, the index mapping at
// bin edges (θh square-root bins, φd folding by reciprocity), no-data cells that stay no-data,
// and bad input (wrong size, wrong dimensions, NaN / Inf) as errors that name the file.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "brdf/angles.h"
#include "brdf/measured_file.h"
#include "brdf/merl/merl_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "support/chi2.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

constexpr size_t N = MerlBrdf::kCells;

// A MERL-like file of `bytes` bytes: the three dims, zeros (valid data) elsewhere, except the
// given doubles at the given data indices. Made sparse (resize), so that malformed full-size
// files cost no disk time.
void make_file(const std::string& path, const int32_t dims[3], uint64_t bytes,
               const std::vector<std::pair<size_t, double>>& values = {}) {
  { std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(dims), std::min<uint64_t>(12, bytes)); }
  std::filesystem::resize_file(path, bytes);
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  for (auto [i, v] : values) {
    f.seekp(std::streamoff(12 + i * 8));
    f.write(reinterpret_cast<const char*>(&v), 8);
  }
}

}  // namespace

TEST_CASE("MERL index mapping at bin edges and reciprocity folding") {
  const double h = kPiD / 2;
  const double eps = 1e-9;
  auto ih = [](size_t c) { return c / (180 * 90); };
  auto id = [](size_t c) { return (c / 180) % 90; };
  auto ip = [](size_t c) { return c % 180; };
  // θh edges: bin i starts at θh = (i/90)² · π/2.
  for (int i : {1, 2, 10, 45, 89}) {
    double edge = double(i) * i / (90.0 * 90.0) * h;
    CHECK(ih(MerlBrdf::cell_index(edge * (1 + eps), 0.3, 0.3)) == size_t(i));
    CHECK(ih(MerlBrdf::cell_index(edge * (1 - eps), 0.3, 0.3)) == size_t(i - 1));
  }
  CHECK(ih(MerlBrdf::cell_index(0.0, 0.3, 0.3)) == 0);
  CHECK(ih(MerlBrdf::cell_index(h, 0.3, 0.3)) == 89);  // clamped
  // θd edges: linear, bin j starts at j/90 · π/2.
  for (int j : {1, 30, 89}) {
    double edge = j / 90.0 * h;
    CHECK(id(MerlBrdf::cell_index(0.3, edge * (1 + eps), 0.3)) == size_t(j));
    CHECK(id(MerlBrdf::cell_index(0.3, edge * (1 - eps), 0.3)) == size_t(j - 1));
  }
  CHECK(id(MerlBrdf::cell_index(0.3, h, 0.3)) == 89);
  // φd edges over [0, π), and φd + π (or a negative φd) lands in the same cell.
  for (int k : {1, 90, 179}) {
    double edge = k / 180.0 * kPiD;
    CHECK(ip(MerlBrdf::cell_index(0.3, 0.3, edge * (1 + eps))) == size_t(k));
    CHECK(ip(MerlBrdf::cell_index(0.3, 0.3, edge * (1 - eps))) == size_t(k - 1));
    CHECK(MerlBrdf::cell_index(0.3, 0.3, edge * (1 + eps) - kPiD) ==
          MerlBrdf::cell_index(0.3, 0.3, edge * (1 + eps)));
  }
  CHECK(ip(MerlBrdf::cell_index(0.3, 0.3, kPiD * (1 - eps))) == 179);
  CHECK(ip(MerlBrdf::cell_index(0.3, 0.3, kPiD * (1 + eps))) == 0);
  // Flat layout φd + 180 (θd + 90 θh).
  CHECK(MerlBrdf::cell_index(0.0, 0.0, 0.0) == 0);
  double th, td, pd;
  MerlBrdf::cell_center(123456, th, td, pd);
  CHECK(MerlBrdf::cell_index(th, td, pd) == 123456);
  // Directions: cell centres converted to (wi, wo) come back to their cell, and swapping wi
  // and wo (φd + π) gives the same cell.
  std::mt19937 rng(2);
  std::uniform_int_distribution<size_t> cell(0, N - 1);
  int tested = 0;
  for (int n = 0; n < 5000; ++n) {
    size_t c = cell(rng);
    MerlBrdf::cell_center(c, th, td, pd);
    Vec3 wi, wo;
    half_diff_to_dirs({float(th), 0.7f, float(td), float(pd)}, wi, wo);
    if (wi.z <= 1e-3f || wo.z <= 1e-3f) continue;
    // θh bin 0 (θh < 1.9e-4 rad): φh, hence φd, is ill-conditioned in float (h comes from a
    // short wi + wo); an isotropic BRDF does not depend on φd there anyway.
    if (ih(c) == 0) continue;
    ++tested;
    REQUIRE(MerlBrdf::cell_index(wi, wo) == long(c));
    REQUIRE(MerlBrdf::cell_index(wo, wi) == long(c));
  }
  CHECK(tested > 1500);
  CHECK(MerlBrdf::cell_index(Vec3{0, 0, 1}, Vec3{0, 0, -1}) == -1);
}

TEST_CASE("MERL write -> read round trip from an analytic model") {
  std::string dir = test::scratch_dir("merl_roundtrip");
  std::string path = dir + "/gold.binary";
  auto model = make_model("ggx_conductor", ModelParams::parse({"metal=gold", "alpha=0.3"}, "test"));
  write_merl_from_model(*model, path);
  CHECK(std::filesystem::file_size(path) == 12 + N * 3 * 8);
  CHECK(detect_measured_format(path) == MeasuredFormat::Merl);
  auto merl = MerlBrdf::load(path);
  CHECK(merl->band_kind() == BandKind::Rgb);
  REQUIRE(merl->bands().size() == 3);
  CHECK(merl->bands()[0] == kRgbNominal[0]);
  // Cells whose centre lies above the horizon hold the model's value at the three nominal
  // wavelengths; the file stores value/scale as double, so reading back is exact to float
  // rounding (relative 2^-23 after the ×scale in double).
  std::mt19937 rng(4);
  std::uniform_int_distribution<size_t> cell(0, N - 1);
  int compared = 0;
  for (int n = 0; n < 3000; ++n) {
    size_t c = cell(rng);
    double th, td, pd;
    MerlBrdf::cell_center(c, th, td, pd);
    Vec3 wi, wo;
    half_diff_to_dirs({float(th), 0.f, float(td), float(pd)}, wi, wo);
    if (!(wi.z > 0 && wo.z > 0)) {
      REQUIRE_FALSE(merl->cell_valid(c));
      continue;
    }
    float rgb[3];
    model->eval(wi, wo, std::span<const float>(kRgbNominal, 3), rgb);
    for (int k = 0; k < 3; ++k)
      REQUIRE(merl->cell_value(k, c) == Approx(rgb[k]).epsilon(1e-6));
    ++compared;
    // Through directions (a φh ≠ 0 rotation of the same pair: the format is isotropic).
    if (wi.z > 1e-2f && wo.z > 1e-2f) {
      Vec3 ri = rotate_z(wi, 1.3f), ro = rotate_z(wo, 1.3f);
      if (MerlBrdf::cell_index(ri, ro) == long(c)) {
        float out[3];
        merl->eval_bands(ri, ro, out);
        for (int k = 0; k < 3; ++k) REQUIRE(out[k] == merl->cell_value(k, c));
        // eval(λ) = Σ channel · rgb_basis(λ)
        float b[3];
        rgb_basis(500.f, b);
        REQUIRE(eval_at(*merl, ri, ro, 500.f) ==
                Approx(out[0] * b[0] + out[1] * b[1] + out[2] * b[2]).epsilon(1e-6));
      }
    }
  }
  CHECK(compared > 1000);
  // The cosine sampler matches its pdf.
  auto r = test::chi2_test_brdf(*merl, normalize(Vec3{0.3f, 0.2f, 0.9f}), {});
  INFO(r.message);
  CHECK(r.passed);
  // describe: format, type, dims, no-data count, ranges, size.
  std::string d = describe_merl(path);
  CHECK_THAT(d, Catch::Contains("MERL") && Catch::Contains("isotropic RGB") &&
                    Catch::Contains("theta_h 90") && Catch::Contains("phi_d 180"));
  CHECK_THAT(d, Catch::Contains("no-data cells: " + std::to_string(merl->no_data_count())));
  CHECK_THAT(d, Catch::Contains("file size: " + std::to_string(12 + N * 24)));
  CHECK_THAT(describe_measured(path), Catch::Contains("MERL"));
  // No temporary file left behind.
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);
}

TEST_CASE("MERL no-data cells stay no-data") {
  std::string path = test::scratch_dir("merl_nodata") + "/holes.binary";
  std::vector<float> v(3 * N, 0.25f);
  // Every cell of θd bin 40 is missing (in one channel only for half of them: still no-data).
  size_t holes = 0;
  for (size_t c = 0; c < N; ++c)
    if ((c / 180) % 90 == 40) {
      v[(c % 2 ? 2 : 0) * N + c] = -1.f;
      ++holes;
    }
  write_merl(path, v);
  auto m = MerlBrdf::load(path);
  CHECK(m->no_data_count() == holes);
  // A pair in θd bin 40: eval 0, valid false; a pair elsewhere: 0.25 in every channel.
  Vec3 wi, wo;
  half_diff_to_dirs({0.2f, 0.f, (40.5f / 90) * kPi / 2, 0.5f}, wi, wo);
  REQUIRE(wi.z > 0);
  REQUIRE(wo.z > 0);
  CHECK_FALSE(m->has_data(wi, wo));
  float out[3] = {9, 9, 9};
  m->eval_bands(wi, wo, out);
  CHECK(out[0] == 0.f);
  CHECK(out[2] == 0.f);
  half_diff_to_dirs({0.2f, 0.f, (30.5f / 90) * kPi / 2, 0.5f}, wi, wo);
  CHECK(m->has_data(wi, wo));
  m->eval_bands(wi, wo, out);
  CHECK(out[1] == Approx(0.25f).epsilon(1e-7));
  CHECK_FALSE(m->has_data(Vec3{0, 0, 1}, Vec3{0, 0, -1}));
  // Written back, the holes are still holes.
  std::vector<float> again(3 * N);
  for (int k = 0; k < 3; ++k)
    for (size_t c = 0; c < N; ++c) again[k * N + c] = m->cell_value(k, c);
  write_merl(path, again);
  CHECK(MerlBrdf::load(path)->no_data_count() == holes);
  CHECK_THAT(describe_merl(path), Catch::Contains("no-data cells: " + std::to_string(holes)));
}

TEST_CASE("MERL bad input is an error naming the file") {
  std::string dir = test::scratch_dir("merl_bad");
  int32_t good[3] = {90, 90, 180};
  const uint64_t full = 12 + uint64_t(N) * 24;
  auto expect_error = [](const std::string& path, const std::string& what) {
    std::string msg = "(no error)";
    try {
      MerlBrdf::load(path);
    } catch (const Error& e) {
      msg = e.what();
    }
    INFO(msg);
    CHECK(msg.find(path) != std::string::npos);
    CHECK(msg.find(what) != std::string::npos);
  };
  CHECK_THROWS_WITH(describe_merl(dir + "/missing.binary"), Catch::Contains("missing.binary"));
  expect_error(dir + "/missing.binary", "cannot open");
  std::string p = dir + "/ok.binary";
  make_file(p, good, full);
  CHECK(MerlBrdf::load(p)->no_data_count() == 0);  // the all-zero file is valid
  p = dir + "/truncated.binary";
  make_file(p, good, full - 8);
  expect_error(p, "expected exactly");
  make_file(p, good, 5);  // not even a header
  expect_error(p, "too short");
  p = dir + "/long.binary";
  make_file(p, good, full + 1);
  expect_error(p, "expected exactly");
  // Wrong dimensions, with a file size consistent with them, and absurd ones (nothing is
  // allocated before the dimensions and the size are checked).
  p = dir + "/dims.binary";
  int32_t bad[3] = {89, 90, 180};
  make_file(p, bad, 12 + uint64_t(89) * 90 * 180 * 24);
  expect_error(p, "90 x 90 x 180");
  int32_t huge[3] = {90, 90, 1 << 30};
  make_file(p, huge, 12);
  expect_error(p, "dimensions");
  int32_t negative[3] = {90, -90, 180};
  make_file(p, negative, full);
  expect_error(p, "dimensions");
  // NaN and Inf name the channel and the cell.
  p = dir + "/nan.binary";
  make_file(p, good, full, {{N + 777, std::numeric_limits<double>::quiet_NaN()}});
  expect_error(p, "green channel at cell 777");
  CHECK_THROWS_WITH(describe_merl(p), Catch::Contains("nan.binary") && Catch::Contains("cell 777"));
  make_file(p, good, full, {{2 * N + 5, -std::numeric_limits<double>::infinity()}});
  expect_error(p, "blue channel at cell 5");
  // Writing refuses NaN and leaves no file behind.
  std::vector<float> v(3 * N, 0.1f);
  v[3] = std::numeric_limits<float>::quiet_NaN();
  std::string out = dir + "/out.binary";
  CHECK_THROWS_WITH(write_merl(out, v), Catch::Contains(out));
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("a MERL file of the wrong size gets the MERL message (size found, size its header holds), not 'not a measured BRDF file'") {
  std::string dir = test::scratch_dir("merl_size");
  int32_t good[3] = {90, 90, 180};
  const uint64_t full = 12 + uint64_t(N) * 24;
  auto error_of = [](const std::string& path) {
    std::string msg = "(no error)";
    try {
      load_measured(path);
    } catch (const Error& e) {
      msg = e.what();
    }
    return msg;
  };
  std::string p = dir + "/cut.binary";
  make_file(p, good, full - 1000);
  CHECK(detect_measured_format(p) == MeasuredFormat::Merl);
  std::string msg = error_of(p);
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains(p) && Catch::Contains(std::to_string(full - 1000) + " bytes") &&
                      Catch::Contains("expected exactly " + std::to_string(full)) &&
                      Catch::Contains("truncated, 1000 bytes missing"));
  CHECK_THAT(msg, !Catch::Contains("not a measured BRDF file"));
  p = dir + "/long.binary";
  make_file(p, good, full + 3);
  msg = error_of(p);
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains(p) && Catch::Contains("3 trailing bytes after the table"));
  // The size a header of other dimensions holds, and that facet reads only 90 x 90 x 180.
  int32_t small[3] = {10, 20, 30};
  p = dir + "/small.binary";
  make_file(p, small, 12 + 10 * 20 * 30 * 24 - 24);
  msg = error_of(p);
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains("expected exactly " + std::to_string(12 + 10 * 20 * 30 * 24)) &&
                      Catch::Contains("10 x 20 x 30") && Catch::Contains("truncated, 24 bytes missing") &&
                      Catch::Contains("facet reads only 90 x 90 x 180"));
  // Not a MERL-like header: still not a measured BRDF file.
  int32_t junk[3] = {0x41414141, 7, 7};
  p = dir + "/junk.binary";
  make_file(p, junk, 100);
  CHECK(detect_measured_format(p) == MeasuredFormat::Unknown);
  CHECK_THAT(error_of(p), Catch::Contains("not a measured BRDF file"));
}
