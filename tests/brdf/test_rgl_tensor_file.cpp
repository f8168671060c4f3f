// Tensor file container (RGL .bsdf, REFERENCES.md §1): write → read round trips of every dtype,
// the 8-byte data alignment, atomic writing, and corrupt headers — truncated at every byte,
// wrong magic, version or dtype, offsets past the end, absurd shapes — each a facet::Error
// naming the file and the field, raised before anything is allocated for the field.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "brdf/rgl/tensor_file.h"
#include "brdf/util/error.h"
#include "support/test_paths.h"

using namespace facet;
namespace fs = std::filesystem;

namespace {

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(b.data(), std::streamsize(b.size()));
}
template <typename T>
void put(std::vector<char>& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

/// A file with one field of each dtype, holding values that exercise its range.
struct AllDtypes {
  std::vector<uint8_t> u8{0, 1, 255};
  std::vector<int8_t> i8{-128, 0, 127};
  std::vector<uint16_t> u16{0, 65535, 1234};
  std::vector<int16_t> i16{-32768, 32767, -5};
  std::vector<uint32_t> u32{0, 4294967295u, 7};
  std::vector<int32_t> i32{std::numeric_limits<int32_t>::min(), 2147483647, -9};
  std::vector<uint64_t> u64{0, 18446744073709551615ull, 11};
  std::vector<int64_t> i64{std::numeric_limits<int64_t>::min(), 9223372036854775807ll, -13};
  std::vector<uint16_t> f16{float_to_half(1.f), float_to_half(-0.5f), float_to_half(65504.f),
                            float_to_half(6.1035156e-05f), float_to_half(5.9604645e-08f)};
  std::vector<float> f32{1.f, -3.25f, 1e-30f, 3e38f};
  std::vector<double> f64{1.0, -1e300, 2.5e-310, 0.1};
  std::vector<TensorWriteField> fields() const {
    return {{"u8", Dtype::U8, {3}, u8.data()},     {"i8", Dtype::I8, {3}, i8.data()},
            {"u16", Dtype::U16, {3}, u16.data()},  {"i16", Dtype::I16, {3}, i16.data()},
            {"u32", Dtype::U32, {3}, u32.data()},  {"i32", Dtype::I32, {3}, i32.data()},
            {"u64", Dtype::U64, {3}, u64.data()},  {"i64", Dtype::I64, {1, 3}, i64.data()},
            {"f16", Dtype::F16, {5}, f16.data()},  {"f32", Dtype::F32, {2, 2}, f32.data()},
            {"f64", Dtype::F64, {2, 1, 2}, f64.data()}, {"empty", Dtype::F32, {0, 4}, nullptr}};
  }
};

template <typename T>
std::vector<T> read_field(const TensorFile& f, const std::string& name) {
  const auto& fld = f.field(name);
  std::vector<T> v(fld.count());
  f.copy_to(fld, 0, v.size(), v.data());
  return v;
}

}  // namespace

TEST_CASE("tensor file: every dtype round-trips exactly, data 8-byte aligned", "[rgl]") {
  std::string dir = test::scratch_dir("tensor_roundtrip");
  std::string path = dir + "/all.bsdf";
  AllDtypes a;
  write_tensor_file(path, a.fields());
  TensorFile f(path);
  REQUIRE(f.fields().size() == 12);
  CHECK(read_field<uint8_t>(f, "u8") == a.u8);
  CHECK(read_field<int8_t>(f, "i8") == a.i8);
  CHECK(read_field<uint16_t>(f, "u16") == a.u16);
  CHECK(read_field<int16_t>(f, "i16") == a.i16);
  CHECK(read_field<uint32_t>(f, "u32") == a.u32);
  CHECK(read_field<int32_t>(f, "i32") == a.i32);
  CHECK(read_field<uint64_t>(f, "u64") == a.u64);
  CHECK(read_field<int64_t>(f, "i64") == a.i64);
  CHECK(read_field<float>(f, "f32") == a.f32);
  CHECK(read_field<double>(f, "f64") == a.f64);
  // f16 decodes to the exact float values it encodes (normal, max, smallest normal, subnormal)
  CHECK(read_field<float>(f, "f16") ==
        std::vector<float>{1.f, -0.5f, 65504.f, 6.1035156e-05f, 5.9604645e-08f});
  CHECK(f.field("i64").shape == std::vector<uint64_t>{1, 3});
  CHECK(f.field("f64").shape_string() == "[2, 1, 2]");
  CHECK(f.field("empty").count() == 0);
  for (const auto& fld : f.fields()) {
    INFO(fld.name);
    CHECK(fld.offset % 8 == 0);
    CHECK(fld.offset >= f.header_end());
  }
  CHECK(f.field("f64").dtype == Dtype::F64);
  CHECK_THROWS_WITH(f.field("nosuch"), Catch::Contains("missing field 'nosuch'"));
  // Nothing but the file itself is left in the directory (the temp file was renamed).
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
}

TEST_CASE("half-float conversion rounds to nearest even and keeps specials", "[rgl]") {
  CHECK(half_to_float(float_to_half(1.f + 1.f / 2048)) == 1.f);  // tie → even
  CHECK(half_to_float(float_to_half(1.f + 3.f / 2048)) == 1.f + 2.f / 1024);
  CHECK(std::isinf(half_to_float(float_to_half(1e6f))));
  CHECK(std::isnan(half_to_float(float_to_half(std::nanf("")))));
  CHECK(half_to_float(float_to_half(-0.f)) == 0.f);
  CHECK(std::signbit(half_to_float(float_to_half(-0.f))));
}

TEST_CASE("tensor file: a failed write leaves no file behind", "[rgl]") {
  std::string dir = test::scratch_dir("tensor_failed_write");
  std::vector<float> v{1, 2};
  CHECK_THROWS_AS(write_tensor_file(dir + "/no/such/dir/x.bsdf", {{"a", Dtype::F32, {2}, v.data()}}),
                  Error);
  // a field without data or a duplicated name is refused before anything is written
  CHECK_THROWS_WITH(write_tensor_file(dir + "/x.bsdf", {{"a", Dtype::F32, {2}, nullptr}}),
                    Catch::Contains("'a' has no data"));
  CHECK_THROWS_WITH(write_tensor_file(dir + "/x.bsdf", {{"a", Dtype::F32, {2}, v.data()},
                                                         {"a", Dtype::F32, {2}, v.data()}}),
                    Catch::Contains("given twice"));
  CHECK(fs::is_empty(dir));
}

TEST_CASE("tensor file: truncation at every byte is a clear error", "[rgl]") {
  std::string dir = test::scratch_dir("tensor_truncated");
  std::string path = dir + "/full.bsdf", cut = dir + "/cut.bsdf";
  AllDtypes a;
  write_tensor_file(path, a.fields());
  std::vector<char> bytes = read_bytes(path);
  const uint64_t header_end = TensorFile(path).header_end();
  fs::copy_file(path, cut);
  for (size_t len = bytes.size(); len-- > 0;) {  // cut one more byte off the end each time
    fs::resize_file(cut, len);
    INFO("truncated to " << len << " of " << bytes.size() << " bytes");
    try {
      TensorFile f(cut);
      FAIL("no error");
    } catch (const Error& e) {
      std::string msg = e.what();
      CHECK(msg.find(cut) != std::string::npos);  // names the file ...
      // ... and says why: too short for the preamble or the field headers, or a data block
      // that runs past the end.
      if (len < header_end)
        CHECK((msg.find("truncated") != std::string::npos ||
               msg.find("field count 12 is impossible") != std::string::npos));
      else
        CHECK(msg.find("runs past the end of the file") != std::string::npos);
    }
  }
}

TEST_CASE("tensor file: corrupt headers name what is wrong", "[rgl]") {
  std::string dir = test::scratch_dir("tensor_corrupt");
  std::string path = dir + "/good.bsdf", bad = dir + "/bad.bsdf";
  std::vector<float> v{1, 2, 3, 4};
  write_tensor_file(path, {{"data", Dtype::F32, {2, 2}, v.data()}});
  const std::vector<char> good = read_bytes(path);
  // layout: magic 0..11, version 12..13, count 14..17, name length 18..19, "data" 20..23,
  // ndim 24..25, dtype 26, offset 27..34, shape 35..50
  auto expect_error = [&](std::vector<char> b, const char* what) {
    write_bytes(bad, b);
    CHECK_THROWS_WITH(TensorFile(bad), Catch::Contains(what) && Catch::Contains(bad));
  };
  auto b = good;
  b[3] = 'X';
  expect_error(b, "not a tensor file");
  b = good;
  b[12] = 2;
  expect_error(b, "unsupported tensor file version 2.0");
  b = good;
  b[26] = 12;
  expect_error(b, "field 'data' (name at byte 20): unknown dtype code 12");
  b = good;
  b[26] = 0;
  expect_error(b, "unknown dtype code 0");
  b = good;
  put<uint32_t>(b, 14, 0xffffffffu);
  expect_error(b, "field count 4294967295 is impossible");
  b = good;
  put<uint64_t>(b, 27, uint64_t(good.size()) - 8);  // 16 bytes of data starting 8 before the end
  expect_error(b, "runs past the end of the file");
  b = good;
  put<uint64_t>(b, 27, ~uint64_t(0));  // offset + size overflows 64 bits
  expect_error(b, "runs past the end of the file");
  b = good;
  put<uint64_t>(b, 27, 8);
  expect_error(b, "points into the header");
  // Absurd shapes: far more than the file holds, and a product that overflows 64 bits. These
  // would be multi-exabyte allocations; the error comes first (and ASan would catch one).
  b = good;
  put<uint64_t>(b, 35, uint64_t(1) << 40);
  expect_error(b, "is larger than the whole file");
  b = good;
  put<uint64_t>(b, 35, uint64_t(1) << 62);
  put<uint64_t>(b, 43, uint64_t(1) << 62);
  expect_error(b, "is larger than the whole file");
  b = good;
  put<uint16_t>(b, 24, 60000);  // ndim: the shape would run past the end
  expect_error(b, "truncated in the header of field #0 'data' (name at byte 20): its shape");
  b = good;
  put<uint16_t>(b, 18, 60000);  // name length
  expect_error(b, "truncated in the header of field #0: its name needs");
  CHECK_THROWS_WITH(TensorFile(dir + "/missing.bsdf"), Catch::Contains("cannot open"));
  CHECK_THROWS_WITH(TensorFile(dir), Catch::Contains("not a regular file"));
}

TEST_CASE("tensor file: a corrupt field name is printed escaped and cut, with its byte offset", "[rgl]") {
  std::string dir = test::scratch_dir("tensor_corrupt_name");
  std::string path = dir + "/name.bsdf";
  std::vector<float> v{1, 2, 3, 4};
  write_tensor_file(path, {{"data", Dtype::F32, {2, 2}, v.data()}});
  std::vector<char> b = read_bytes(path);
  b[21] = '\x1b';  // "d\x1b\xffa": an escape and a byte no terminal shows
  b[22] = '\xff';
  b[26] = 12;      // and a bad dtype, so the name is printed
  write_bytes(path, b);
  std::string msg;
  try {
    TensorFile f(path);
  } catch (const Error& e) {
    msg = e.what();
  }
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains(path) && Catch::Contains("field 'd\\x1b\\xffa' (name at byte 20)") &&
                      Catch::Contains("unknown dtype code 12"));
  CHECK(msg.find('\x1b') == std::string::npos);
  CHECK(msg.find('\xff') == std::string::npos);

  // A long name of control bytes: cut, its length said, nothing raw in the message.
  const std::string name(300, '\x07');
  write_tensor_file(path, {{name, Dtype::F32, {2, 2}, v.data()}});
  b = read_bytes(path);
  b[18 + 2 + 300 + 2] = 0;  // its dtype
  write_bytes(path, b);
  msg.clear();
  try {
    TensorFile f(path);
  } catch (const Error& e) {
    msg = e.what();
  }
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains("\\x07\\x07") && Catch::Contains("...' (300 bytes) (name at byte 20)"));
  CHECK(msg.find('\x07') == std::string::npos);
  CHECK(msg.size() < 400);
}
