// Bad RGL .bsdf files: truncated at every byte, missing fields, wrong dtypes and shapes,
// inconsistent incidence grids, NaN/Inf and negative densities, absurd sizes — each must be a
// facet::Error that names the file and the field, from load_rgl and describe_rgl alike; never
// a crash, a huge allocation or a NaN. (CI runs these under ASan and UBSan too.)
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "brdf/measured_file.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/util/error.h"
#include "rgl_test_tables.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

/// The fields write_rgl_file would write, as an editable list (data pointers into t).
std::vector<TensorWriteField> fields_of(const RglTables& t) {
  const uint64_t np = t.n_phi(), nt = t.n_theta();
  std::vector<TensorWriteField> f{
      {"description", Dtype::U8, {t.description.size()}, t.description.data()},
      {"phi_i", Dtype::F32, {np}, t.phi_i.data()},
      {"theta_i", Dtype::F32, {nt}, t.theta_i.data()},
      {"sigma", Dtype::F32, {t.sigma_h, t.sigma_w}, t.sigma.data()},
      {"ndf", Dtype::F32, {t.ndf_h, t.ndf_w}, t.ndf.data()},
      {"vndf", Dtype::F32, {np, nt, t.vndf_h, t.vndf_w}, t.vndf.data()},
      {"luminance", Dtype::F32, {np, nt, t.n, t.n}, t.luminance.data()},
      {"jacobian", Dtype::U8, {1}, &t.jacobian}};
  if (t.rgb) {
    f.push_back({"rgb", Dtype::F32, {np, nt, 3, t.n, t.n}, t.values.data()});
  } else {
    f.push_back({"wavelengths", Dtype::F32, {t.wavelengths.size()}, t.wavelengths.data()});
    f.push_back({"spectra", Dtype::F32, {np, nt, t.wavelengths.size(), t.n, t.n}, t.values.data()});
  }
  return f;
}

TensorWriteField& named(std::vector<TensorWriteField>& f, const std::string& name) {
  for (auto& x : f)
    if (x.name == name) return x;
  throw std::logic_error("no field " + name);
}

struct Scratch {
  std::string dir = test::scratch_dir("rgl_bad_input");
  std::string path = dir + "/bad.bsdf";
  /// Write the fields and expect both load_rgl and describe_rgl to fail naming file and field.
  void expect_error(const std::vector<TensorWriteField>& f, const std::string& field,
                    const std::string& what) {
    write_tensor_file(path, f);
    INFO("field " << field << ": " << what);
    CHECK_THROWS_WITH(load_rgl(path, {}), Catch::Contains(path) &&
                                              Catch::Contains("'" + field + "'") &&
                                              Catch::Contains(what));
    CHECK_THROWS_AS(describe_rgl(path), Error);
  }
};

test::RandomTablesSpec small_spec(bool rgb) {
  test::RandomTablesSpec s;
  s.rgb = rgb;
  s.n_phi = 3;
  s.n_theta = 2;
  s.ndf_w = s.ndf_h = s.vndf_w = s.vndf_h = s.n = 2;
  s.wavelengths = {450.f, 650.f};
  return s;
}

}  // namespace

TEST_CASE("RGL file truncated at every byte: an error naming the file", "[rgl]") {
  Scratch sc;
  for (bool rgb : {false, true}) {
    RglTables t = test::random_rgl_tables(small_spec(rgb), 1);
    std::string full = sc.dir + "/full.bsdf";
    write_rgl_file(full, t);
    REQUIRE_NOTHROW(load_rgl(full, {}));
    const size_t size = std::filesystem::file_size(full);
    std::filesystem::copy_file(full, sc.path, std::filesystem::copy_options::overwrite_existing);
    for (size_t len = size; len-- > 0;) {  // cut one more byte off the end each time
      std::filesystem::resize_file(sc.path, len);
      INFO((rgb ? "RGB" : "spectral") << " file cut to " << len << " of " << size);
      CHECK_THROWS_WITH(load_rgl(sc.path, {}), Catch::Contains(sc.path));
      CHECK_THROWS_AS(describe_rgl(sc.path), Error);
      CHECK_THROWS_AS(load_measured(sc.path), Error);
    }
  }
}

TEST_CASE("RGL file with a missing field", "[rgl]") {
  Scratch sc;
  RglTables t = test::random_rgl_tables(small_spec(false), 2);
  for (const char* name : {"description", "theta_i", "phi_i", "ndf", "sigma", "vndf",
                           "luminance", "jacobian", "wavelengths"}) {
    auto f = fields_of(t);
    f.erase(std::find_if(f.begin(), f.end(), [&](auto& x) { return x.name == name; }));
    sc.expect_error(f, name, "missing field");
  }
  auto f = fields_of(t);
  f.pop_back();  // spectra
  sc.expect_error(f, "spectra", "or 'rgb' (RGB files)");
}

TEST_CASE("RGL file with wrong dtypes", "[rgl]") {
  Scratch sc;
  RglTables t = test::random_rgl_tables(small_spec(false), 3);
  std::vector<double> wide(t.values.size() + 64, 0.5);  // enough f64s for any field here
  for (const char* name : {"theta_i", "phi_i", "ndf", "sigma", "vndf", "luminance", "spectra",
                           "wavelengths"}) {
    auto f = fields_of(t);
    named(f, name).dtype = Dtype::F64;
    named(f, name).data = wide.data();
    sc.expect_error(f, name, "expected f32");
  }
  auto f = fields_of(t);
  uint32_t flag = 1;
  named(f, "jacobian").dtype = Dtype::U32;
  named(f, "jacobian").data = &flag;
  sc.expect_error(f, "jacobian", "expected u8");
  f = fields_of(t);
  named(f, "description").dtype = Dtype::I8;
  sc.expect_error(f, "description", "expected u8");
  RglTables c = test::random_rgl_tables(small_spec(true), 3);
  f = fields_of(c);
  std::vector<uint16_t> mask(4, 0xffff);
  f.push_back({"valid", Dtype::U16, {4}, mask.data()});
  sc.expect_error(f, "valid", "bit-packed u8 mask");
}

TEST_CASE("RGL file with wrong or inconsistent shapes", "[rgl]") {
  Scratch sc;
  RglTables t = test::random_rgl_tables(small_spec(false), 4);  // 3 φi, 2 θi, 2 bands, 2×2
  std::vector<float> big(4096, 0.5f);
  auto with_shape = [&](const char* name, std::vector<uint64_t> shape) {
    auto f = fields_of(t);
    named(f, name).shape = shape;
    named(f, name).data = big.data();
    return f;
  };
  sc.expect_error(with_shape("vndf", {2, 2, 2, 2}), "vndf", "the number of phi_i values");
  sc.expect_error(with_shape("vndf", {3, 3, 2, 2}), "vndf", "the number of theta_i values");
  sc.expect_error(with_shape("vndf", {3, 2, 2}), "vndf", "expected f32 [Nphi, Ntheta, H, W]");
  sc.expect_error(with_shape("vndf", {3, 2, 1, 8}), "vndf", "at least 2 x 2 nodes");
  sc.expect_error(with_shape("luminance", {3, 2, 2, 3}), "luminance", "tables are square");
  sc.expect_error(with_shape("luminance", {3, 2, 1, 1}), "luminance", "at least 2 x 2");
  sc.expect_error(with_shape("spectra", {3, 2, 3, 2, 2}), "spectra", "the number of wavelengths");
  sc.expect_error(with_shape("spectra", {3, 2, 2, 3, 3}), "spectra", "the luminance table size");
  sc.expect_error(with_shape("ndf", {16}), "ndf", "expected f32 [H, W]");
  sc.expect_error(with_shape("sigma", {2, 1}), "sigma", "at least 2 x 2");
  sc.expect_error(with_shape("theta_i", {0}), "vndf", "the number of theta_i values");
  sc.expect_error(with_shape("jacobian", {2}), "jacobian", "one flag byte");
  RglTables c = test::random_rgl_tables(small_spec(true), 4);
  auto f = fields_of(c);
  named(f, "rgb").shape = {3, 2, 4, 2, 2};
  named(f, "rgb").data = big.data();
  sc.expect_error(f, "rgb", "three colour channels");
  // A shape that would need exabytes: refused from the header, before any allocation.
  f = fields_of(t);
  named(f, "spectra").shape = {3, 2, 2, 2, 2};
  write_tensor_file(sc.path, f);
  {  // patch the stored shape of 'spectra' to 2^40 bands
    std::fstream io(sc.path, std::ios::binary | std::ios::in | std::ios::out);
    std::vector<char> b{std::istreambuf_iterator<char>(io), std::istreambuf_iterator<char>()};
    std::string key = "spectra";
    size_t at = std::search(b.begin(), b.end(), key.begin(), key.end()) - b.begin();
    uint64_t huge = uint64_t(1) << 40;
    io.seekp(std::streamoff(at + key.size() + 2 + 1 + 8 + 2 * 8));
    io.write(reinterpret_cast<const char*>(&huge), 8);
  }
  CHECK_THROWS_WITH(load_rgl(sc.path, {}), Catch::Contains("'spectra'") &&
                                               Catch::Contains("larger than the whole file"));
}

TEST_CASE("RGL file with bad values: NaN, Inf, negative densities, bad grids", "[rgl]") {
  Scratch sc;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  auto corrupt = [&](bool rgb, auto edit, const char* field, const char* what) {
    RglTables t = test::random_rgl_tables(small_spec(rgb), 5);
    if (!rgb) {
      t.wavelengths = {450.f, 650.f};
    }
    edit(t);
    sc.expect_error(fields_of(t), field, what);
  };
  corrupt(false, [&](RglTables& t) { t.values[5] = nan; }, "spectra", "non-finite value (nan) at element 5");
  corrupt(true, [&](RglTables& t) { t.values[7] = -inf; }, "rgb", "non-finite value (-inf) at element 7");
  corrupt(false, [&](RglTables& t) { t.vndf[3] = inf; }, "vndf", "non-finite");
  corrupt(false, [&](RglTables& t) { t.ndf[1] = nan; }, "ndf", "non-finite");
  corrupt(false, [&](RglTables& t) { t.sigma[2] = -0.5f; }, "sigma", "negative value");
  corrupt(false, [&](RglTables& t) { t.luminance[0] = -1.f; }, "luminance", "must be >= 0");
  corrupt(false, [&](RglTables& t) { t.theta_i[1] = t.theta_i[0]; }, "theta_i", "strictly increasing");
  corrupt(false, [&](RglTables& t) { t.theta_i[1] = 2.f; }, "theta_i", "outside [0,");
  corrupt(false, [&](RglTables& t) { t.theta_i[0] = nan; }, "theta_i", "outside [0,");
  corrupt(false, [&](RglTables& t) { t.phi_i = {-kPi, -kPi + kPi / 3, -kPi + 2 * kPi / 3}; }, "phi_i", "reduction 1, 2 or 4");
  corrupt(false, [&](RglTables& t) { t.phi_i[2] = 4.f; }, "phi_i", "outside [");
  corrupt(false, [&](RglTables& t) { t.wavelengths = {650.f, 450.f}; }, "wavelengths", "strictly increasing");
  corrupt(false, [&](RglTables& t) { t.wavelengths = {450.f, inf}; }, "wavelengths", "outside [");
  // the in-memory constructor checks the same things
  RglTables t = test::random_rgl_tables(small_spec(false), 6);
  t.values[0] = nan;
  CHECK_THROWS_WITH(RglBrdf(t, "mem"), Catch::Contains("'spectra'"));
  t = test::random_rgl_tables(small_spec(false), 6);
  t.values.pop_back();
  CHECK_THROWS_WITH(RglBrdf(t, "mem"), Catch::Contains("'spectra' has"));
  CHECK_THROWS_WITH(write_rgl_file(sc.dir + "/never.bsdf", t), Catch::Contains("'spectra' has"));
}
