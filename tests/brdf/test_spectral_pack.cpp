// Spectral packs (brdf/rgl/spectral_pack.h): the recomputed vndf is the acquisition's, a pack
// at full rank gives the spectra back to f16 rounding, spectra of rank 1 come back at rank 1,
// packs load and describe as measured files, and malformed packs are refused naming the file
// and the field.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>

#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/util/error.h"
#include "brdf/angles.h"
#include "rgl_test_models.h"
#include "support/tensor_rewrite.h"
#include "support/test_paths.h"

using namespace facet;
using test::TestAnisoGgx;
using test::FieldEdit;
using test::rewrite;

namespace {

AcquisitionSettings small(bool iso = false) {
  AcquisitionSettings s = acquisition_preset("small", false, iso);
  s.progress = false;
  s.description = "pack test";
  return s;
}

/// Largest ‖decoded row − row‖ over the incidence's largest row norm, over incidences.
double worst_row_error(const RglTables& a, const RglTables& b) {
  const size_t nb = a.n_bands(), nn = size_t(a.n) * a.n, slices = a.n_phi() * a.n_theta();
  double worst = 0;
  for (size_t s = 0; s < slices; ++s) {
    double top = 0, err = 0;
    for (size_t j = 0; j < nn; ++j) {
      double r2 = 0, e2 = 0;
      for (size_t k = 0; k < nb; ++k) {
        const double x = a.values[(s * nb + k) * nn + j], y = b.values[(s * nb + k) * nn + j];
        r2 += x * x;
        e2 += (x - y) * (x - y);
      }
      top = std::max(top, std::sqrt(r2));
      err = std::max(err, std::sqrt(e2));
    }
    if (top > 0) worst = std::max(worst, err / top);
  }
  return worst;
}


/// The message of the error reading path as a pack, or "" if it reads.
std::string read_error(const std::string& path) {
  try {
    TensorFile f(path);
    read_spectral_pack(f);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("spectral pack: the recomputed vndf is the one the acquisition stores, bit for bit", "[rgl][pack]") {
  TestAnisoGgx model(0.3f, 0.15f);
  for (bool iso : {false, true}) {
    INFO((iso ? "isotropic" : "anisotropic"));
    const RglTables t = acquire_rgl(model, small(iso));
    const std::vector<float> v = vndf_tables(t, t.vndf_w);
    REQUIRE(v.size() == t.vndf.size());
    size_t differ = 0;
    for (size_t i = 0; i < v.size(); ++i) differ += v[i] != t.vndf[i];
    CHECK(differ == 0);
  }
}

TEST_CASE("spectral pack: at full rank the spectra come back to f16 rounding, and the pack evaluates as the file", "[rgl][pack]") {
  const std::string dir = test::scratch_dir("pack_full");
  TestAnisoGgx model(0.3f, 0.15f);  // a Fresnel that varies with wavelength: spectra of full rank
  const RglTables t = acquire_rgl(model, small());
  const int nb = int(t.n_bands());
  for (bool cie : {false, true}) {
    INFO((cie ? "cie" : "flat") << " norm");
    SpectralPackOptions o;
    o.rank = nb;
    o.cie_norm = cie;
    const std::string path = dir + "/full.pack.bsdf";
    const SpectralPackStats st = write_spectral_pack(t, path, o);
    CHECK(!st.vndf_stored);
    TensorFile f(path);
    REQUIRE(is_spectral_pack(f));
    const RglTables d = read_spectral_pack(f);
    CHECK(d.wavelengths == t.wavelengths);
    CHECK(d.vndf == t.vndf);
    CHECK(d.ndf == t.ndf);
    // Each coefficient table is stored over its incidence's largest magnitude in f16: an
    // absolute error of at most 2^-12 of it (half an ulp at the top binade), so a row's error is
    // at most 2^-12·√K of the incidence's largest row in a norm where the basis is orthonormal
    // (flat), and at most the ratio of the largest to the smallest band weight more in the cie
    // norm's (bands of the small preset, 400–700 nm, all within a factor 10 of the largest).
    const double bound = std::ldexp(1.0, -12) * std::sqrt(double(nb)) * (cie ? 10.0 : 1.0);
    CHECK(worst_row_error(t, d) < bound);
    // The decoded pack evaluates as the file does, to that rounding, at random pairs.
    RglBrdf file(t, "file"), pack(d, "pack");
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    double worst = 0, top = 0;
    for (int i = 0; i < 2000; ++i) {
      const Vec3 wi = spherical_direction(std::acos(u(rng)), 2 * kPi * u(rng));
      const Vec3 wo = spherical_direction(std::acos(u(rng)), 2 * kPi * u(rng));
      std::vector<float> a(static_cast<size_t>(nb)), b(static_cast<size_t>(nb));
      file.eval_cos_bands(wi, wo, a);
      pack.eval_cos_bands(wi, wo, b);
      for (int k = 0; k < nb; ++k) {
        worst = std::max(worst, double(std::abs(a[size_t(k)] - b[size_t(k)])));
        top = std::max(top, double(std::abs(a[size_t(k)])));
      }
    }
    REQUIRE(top > 0);
    // An eval is a convex combination of nodes times the same ndf/(4σ) factor.
    CHECK(worst / top < bound);
  }
}

TEST_CASE("spectral pack: spectra of rank 1 come back at rank 1, and a pack loads as a measured file", "[rgl][pack]") {
  const std::string dir = test::scratch_dir("pack_rank1");
  BrdfPtr lambert = make_model("lambertian", ModelParams::parse({}, "test"));
  const RglTables t = acquire_rgl(*lambert, small(true));
  SpectralPackOptions o;
  o.rank = 1;
  const std::string path = dir + "/lambert.pack.bsdf";
  const SpectralPackStats st = write_spectral_pack(t, path, o);
  // Every row is a multiple of one spectrum: the rank-1 basis holds it, and a row's error is its
  // coefficient's f16 rounding, half an ulp: at most 2^-11 relative (at the bottom of a binade;
  // the rows lie within f16's normal range of their incidence's largest).
  CHECK(st.row_rel_p99 < std::ldexp(1.0, -11));
  CHECK(st.bytes < TensorFile(path).file_size() + 1);
  TensorFile f(path);
  CHECK(worst_row_error(t, read_spectral_pack(f)) < std::ldexp(1.0, -11));
  // Loaded by the measured loader, described as a pack.
  BrdfPtr m = load_rgl(path, {});
  CHECK(m->bands().size() == t.n_bands());
  CHECK(m->isotropic());
  const std::string info = describe_rgl(path);
  CHECK(info.find("spectral pack") != std::string::npos);
  CHECK(info.find("rank-1") != std::string::npos);
  // A band range holds only the bands it needs, decoded the same.
  LoadOptions lo;
  lo.lambda_min = 500.f;
  lo.lambda_max = 600.f;
  const RglTables sub = read_spectral_pack(f, lo);
  CHECK(sub.n_bands() < t.n_bands());
  CHECK(sub.luminance == read_spectral_pack(f).luminance);
}

TEST_CASE("spectral pack: what cannot be packed and malformed packs are refused, naming the file and the field", "[rgl][pack]") {
  const std::string dir = test::scratch_dir("pack_bad");
  TestAnisoGgx model(0.3f, 0.15f);
  const RglTables t = acquire_rgl(model, small());
  SpectralPackOptions o;
  o.rank = 3;
  const std::string good = dir + "/good.pack.bsdf";
  write_spectral_pack(t, good, o);
  REQUIRE(read_error(good).empty());

  // Writing: RGB tables, ranks outside 1 .. bands.
  AcquisitionSettings rgb = small();
  rgb.rgb = true;
  CHECK_THROWS_WITH(write_spectral_pack(acquire_rgl(model, rgb), dir + "/x.bsdf", o),
                    Catch::Contains("x.bsdf") && Catch::Contains("RGB"));
  for (int r : {0, int(t.n_bands()) + 1}) {
    o.rank = r;
    CHECK_THROWS_WITH(write_spectral_pack(t, dir + "/y.bsdf", o), Catch::Contains("y.bsdf") && Catch::Contains("rank"));
  }

  // Reading: one field made wrong at a time.
  struct Case {
    const char* what;
    FieldEdit edit;
    const char* field;
  };
  auto set_f32 = [](const char* field, size_t index, float value) {
    return FieldEdit([=](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
      if (n == field) std::memcpy(d.data() + 4 * index, &value, 4);
    });
  };
  const std::vector<Case> cases = {
      {"a NaN basis entry", set_f32("pack_basis", 3, std::nanf("")), "pack_basis"},
      {"a negative scale", set_f32("pack_scale", 1, -1.f), "pack_scale"},
      {"an infinite coefficient",
       [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         const uint16_t inf = 0x7c00;
         if (n == "pack_coeffs") std::memcpy(d.data() + 10, &inf, 2);
       },
       "pack_coeffs"},
      {"version 2",
       [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         const uint32_t v = 2;
         if (n == "pack_version") std::memcpy(d.data(), &v, 4);
       },
       "version 2"},
      {"a vndf side of 5000",
       [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         const uint32_t v[2] = {5000, 5000};
         if (n == "vndf_size") std::memcpy(d.data(), v, 8);
       },
       "vndf_size"},
      {"a non-square recomputed vndf",
       [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         const uint32_t v[2] = {32, 16};
         if (n == "vndf_size") std::memcpy(d.data(), v, 8);
       },
       "vndf_size"},
      {"a basis of another rank than the coefficients",
       [](std::string& n, Dtype&, std::vector<uint64_t>& s, std::vector<std::byte>& d) {
         if (n == "pack_basis") {
           s[0] -= 1;
           d.resize(d.size() - 4 * s[1]);
         }
       },
       "pack_scale"},
      {"coefficients in f32",
       [](std::string& n, Dtype& t, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         if (n == "pack_coeffs") {
           t = Dtype::F32;
           d.resize(d.size() * 2);
         }
       },
       "pack_coeffs"},
      {"no basis",
       [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>&) {
         if (n == "pack_basis") n.clear();
       },
       "pack_basis"},
      {"wavelengths out of order", set_f32("wavelengths", 2, 100.f), "wavelengths"},
      {"a NaN ndf value", set_f32("ndf", 5, std::nanf("")), "ndf"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const std::string path = dir + "/bad.pack.bsdf";
    rewrite(good, path, c.edit);
    const std::string msg = read_error(path);
    CHECK(msg.find("bad.pack.bsdf") != std::string::npos);
    CHECK(msg.find(c.field) != std::string::npos);
  }
  // A truncated pack: the container's own check names the file.
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (size_t keep : {size_t(16), bytes.size() / 2, bytes.size() - 1}) {
    INFO("truncated to " << keep << " bytes");
    const std::string path = dir + "/cut.pack.bsdf";
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(keep));
    CHECK(read_error(path).find("cut.pack.bsdf") != std::string::npos);
  }
}
