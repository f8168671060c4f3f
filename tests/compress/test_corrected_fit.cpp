// Corrected fits (compress/corrected_fit.h): decoded with the correction zeroed they are the fit
// measured at their own nodes; with a correction of the file's N × N nodes the luminance is
// the file's at every node to f16 rounding; the correction's error falls on nested grids; band
// subsets, RGB files and isotropic files decode; bad inputs and malformed files are refused
// naming the file (and the field).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "brdf/angles.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "compress/half.h"
#include "support/tensor_rewrite.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;
using test::rewrite;

namespace {

/// A small RGL file of an analytic model ("small" acquisition preset) and its `tiny` fit.
struct Fixture {
  std::string file, fit;
};
Fixture make_fixture(const std::string& model, bool rgb, bool isotropic, const std::string& dir) {
  AcquisitionSettings s = acquisition_preset("small", rgb, isotropic);
  s.progress = false;
  s.description = "corrected fit test";
  Fixture f{dir + "/" + model + (rgb ? "_rgb" : "") + (isotropic ? "_iso" : "") + ".bsdf", ""};
  f.fit = f.file + ".fbrdf";
  write_rgl_file(f.file, acquire_rgl(*make_model(model, {}), s));
  FitOptions o;
  o.preset = "tiny";
  o.progress = false;
  o.validation_pairs = 0;
  save_fit(fit_brdf(*load_measured(f.file), o), f.fit);
  return f;
}

double luminance(const std::vector<double>& w, const std::vector<float>& v) {
  double l = 0;
  for (size_t b = 0; b < v.size(); ++b) l += w[b] * v[b];
  return l;
}

/// The largest |ln(L_a / L_b)| of two materials' luminance (the file's weights) at the data
/// nodes of tables t (grid incidences up to 75°, cos θo ≥ 0.1, where both are above 1e-3 of the
/// incidence's largest), and how many nodes were compared. The column x = 0 is left out: it is
/// the pole θh = 0, one direction for every y, where a table read back blends the column's nodes
/// (a fit's D need not be the same at every φh there; an analytic model's is).
std::pair<double, int> node_log_ratio(const Brdf& a, const Brdf& b, const RglTables& t) {
  Warp2D<2> vndf(t.vndf_w, t.vndf_h, t.vndf, {t.phi_i, t.theta_i}, Warp2D<2>::Kind::Distribution);
  const std::vector<double> w = luminance_weights(t.wavelengths);
  std::vector<float> fa(t.wavelengths.size()), fb(t.wavelengths.size());
  double worst = 0;
  int count = 0;
  for (float phi : t.phi_i)
    for (float theta : t.theta_i) {
      if (theta > 75.f * kPi / 180.f) continue;
      const Vec3 wi = spherical_direction(theta, phi);
      const float param[2] = {phi, theta};
      std::vector<std::pair<double, double>> pairs;
      double top = 0;
      for (uint32_t y = 0; y < t.n; ++y)
        for (uint32_t x = 1; x < t.n; ++x) {
          const Vec2 u = vndf.sample({float(x) / (t.n - 1), float(y) / (t.n - 1)}, param).first;
          const Vec3 h = spherical_direction(rgl_u_to_theta(u.x), rgl_u_to_phi(u.y) + (t.isotropic() ? phi : 0.f));
          const Vec3 wo = normalize(reflect(wi, h));
          if (wo.z < 0.1f) continue;
          a.eval(wi, wo, t.wavelengths, fa);
          b.eval(wi, wo, t.wavelengths, fb);
          pairs.push_back({luminance(w, fa), luminance(w, fb)});
          top = std::max(top, pairs.back().first);
        }
      for (const auto& [la, lb] : pairs)
        if (la > 1e-3 * top && lb > 1e-3 * top) {
          worst = std::max(worst, std::abs(std::log(la / lb)));
          ++count;
        }
    }
  return {worst, count};
}

}  // namespace

TEST_CASE("corrected fit: with the correction zeroed, the decoded tables are the fit measured at their nodes") {
  const std::string dir = test::scratch_dir("corrected_fit_zero");
  const Fixture f = make_fixture("morpho", false, false, dir);
  const std::string cf = dir + "/c.bsdf", zero = dir + "/zero.bsdf";
  CorrectionOptions o;
  o.grid = 4;
  write_corrected_fit(f.file, f.fit, cf, o);
  rewrite(cf, zero, [](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
    if (n == "correction") std::fill(d.begin(), d.end(), std::byte{0});
  });
  const RglTables t = read_corrected_fit(TensorFile(zero));
  const RglBrdf decoded(t, zero);
  const BrdfPtr fit = load_fbrdf(f.fit);
  // At the nodes: float rounding of the reader's ndf/(4σ) factor and of the warp's inverse.
  const auto [err, count] = node_log_ratio(decoded, *fit, t);
  CHECK(count > 100);
  CHECK(err < 1e-3);
  // The same tables as the file's: incidences, data nodes, ndf (to f16), the fit's bands.
  const RglTables file = read_rgl_tables(TensorFile(f.file));
  CHECK(t.phi_i == file.phi_i);
  CHECK(t.theta_i == file.theta_i);
  CHECK(t.n == file.n);
  CHECK(t.wavelengths == std::vector<float>(fit->bands().begin(), fit->bands().end()));
}

TEST_CASE("corrected fit: a correction of every data node gives the file's luminance at every node") {
  const std::string dir = test::scratch_dir("corrected_fit_exact");
  for (bool iso : {false, true}) {
    CAPTURE(iso);
    const Fixture f = make_fixture(iso ? "plastic" : "morpho", false, iso, dir);
    const std::string cf = dir + "/exact.bsdf";
    CorrectionOptions o;
    o.grid = read_rgl_tables(TensorFile(f.file)).n;  // M = N: a node of the correction at every data node
    const CorrectedFitStats st = write_corrected_fit(f.file, f.fit, cf, o);
    // ln ratios stored in f16: within ±ln 100 < 8 the rounding is at most 2⁻⁹ (half of 2⁻⁸).
    CHECK(st.log_rms_before > 0.1);
    CHECK(st.log_rms_after < 0.002);
    const RglTables t = read_corrected_fit(TensorFile(cf));
    const RglBrdf decoded(t, cf);
    const BrdfPtr file = load_measured(f.file);
    const BrdfPtr fit = load_fbrdf(f.fit);
    // At the decoded tables' nodes, the luminance is the file's there: the f16 bound, and the
    // file's value read between its own nodes (its warp from the f32 ndf, ours from the f16
    // one: nodes moved by ~1e-4 of the square, bilinear in between) — 1 % leaves room for it.
    const auto [after, n_after] = node_log_ratio(decoded, *file, t);
    const auto [before, n_before] = node_log_ratio(*fit, *file, t);
    CHECK(n_after > 100);
    CHECK(after < 0.01);
    CHECK(before > 0.3);  // the fit alone is far off at some nodes: the check can fail
  }
}

TEST_CASE("corrected fit: the correction's error falls on nested grids, and decodes any band subset") {
  const std::string dir = test::scratch_dir("corrected_fit_nested");
  const Fixture f = make_fixture("morpho", false, false, dir);
  double last = 1e30;
  for (uint32_t m : {2u, 3u, 5u, 9u}) {  // M − 1 doubles: each grid's bilinear space holds the last's
    CAPTURE(m);
    CorrectionOptions o;
    o.grid = m;
    const CorrectedFitStats st = write_corrected_fit(f.file, f.fit, dir + "/m.bsdf", o);
    CHECK(st.log_rms_after < st.log_rms_before);
    CHECK(st.log_rms_after <= last + 0.002);  // least squares on nested spaces; f16 rounding
    last = st.log_rms_after;
    CHECK(st.bytes > st.fit_bytes);
    CHECK(st.grid == m);
  }
  // A band subset: the bands asked for (and a neighbour each side), the luminance of them all.
  const std::string cf = dir + "/m.bsdf";
  const RglTables all = read_corrected_fit(TensorFile(cf));
  LoadOptions lo;
  lo.lambda_min = 500.f;
  lo.lambda_max = 600.f;
  const RglTables part = read_corrected_fit(TensorFile(cf), lo);
  REQUIRE(part.wavelengths.size() < all.wavelengths.size());
  REQUIRE(part.wavelengths.size() >= 2);
  CHECK(part.luminance == all.luminance);
  const size_t nn = size_t(all.n) * all.n, nb = all.n_bands(), np = part.n_bands();
  bool same = true;
  for (size_t s = 0; s < all.n_phi() * all.n_theta(); ++s)
    for (size_t b = 0; b < np; ++b)
      for (size_t j = 0; j < nn; ++j)
        same = same && part.values[(s * np + b) * nn + j] == all.values[(s * nb + part.first_band + b) * nn + j];
  CHECK(same);
  CHECK(all.wavelengths[part.first_band] == part.wavelengths[0]);
}

TEST_CASE("corrected fit: decoded for rendering, its spectra held as a basis whose error falls with the rank") {
  const std::string dir = test::scratch_dir("corrected_fit_basis");
  const Fixture f = make_fixture("morpho", false, false, dir);
  const std::string cf = dir + "/c.bsdf";
  CorrectionOptions o;
  o.grid = 4;
  write_corrected_fit(f.file, f.fit, cf, o);
  const RglTables all = read_corrected_fit(TensorFile(cf));
  const size_t nb = all.n_bands(), nn = size_t(all.n) * all.n, slices = all.n_phi() * all.n_theta();
  REQUIRE(nb == 8);
  // Loading holds the decoded spectra as hold_spectra_as_basis does (the eye's norm).
  for (int k : {2, 5}) {
    RglTables held = all;
    hold_spectra_as_basis(held, k);
    const RglTables loaded = read_corrected_fit(TensorFile(cf), {}, k);
    REQUIRE(loaded.basis_rank() == size_t(k));
    CHECK(loaded.basis == held.basis);
    CHECK(loaded.values == held.values);
    CHECK(loaded.luminance == all.luminance);  // the sampler's table is the decode's
  }
  // The basis is the top eigenvectors of the rows' Gram matrix in its norm (here every band
  // alike), each row scaled to unit norm, and a row's coefficients are its projection. So the
  // sum over rows of ‖row − Σ_k c_k basis_k‖² / ‖row‖² is the sum of the eigenvalues left out:
  // it falls as K grows (each eigenvalue of these spectra, a fit measured at its nodes, is > 0).
  double last = 1e30;
  for (int k : {1, 2, 3, 5, 7}) {
    CAPTURE(k);
    RglTables held = all;
    hold_spectra_as_basis(held, k, false);
    REQUIRE(held.basis_rank() == size_t(k));
    double e2 = 0;
    size_t rows = 0;
    for (size_t s = 0; s < slices; ++s)
      for (size_t j = 0; j < nn; ++j) {
        double r2 = 0, d2 = 0;
        for (size_t b = 0; b < nb; ++b) {
          double v = 0;
          for (int q = 0; q < k; ++q) v += double(held.basis[size_t(q) * nb + b]) * held.values[(s * size_t(k) + size_t(q)) * nn + j];
          const double x = all.values[(s * nb + b) * nn + j];
          r2 += x * x;
          d2 += (v - x) * (v - x);
        }
        if (r2 > 0) {
          e2 += d2 / r2;
          ++rows;
        }
      }
    const double rms = std::sqrt(e2 / double(rows));
    CAPTURE(rms);
    CHECK(rms < last);
    last = rms;
  }
  // Loading does it at kCorrectedFitBasisRank; fewer bands than that are kept as they are.
  const RglTables kept = read_corrected_fit(TensorFile(cf), {}, kCorrectedFitBasisRank);
  CHECK(kept.basis.empty());
  CHECK(kept.values == all.values);
}

TEST_CASE("corrected fit: an RGB file and its RGB fit decode to three channels, through load_material_file") {
  const std::string dir = test::scratch_dir("corrected_fit_rgb");
  const Fixture f = make_fixture("glossy", true, false, dir);
  const std::string cf = dir + "/rgb.bsdf";
  CorrectionOptions o;
  o.grid = 16;
  const CorrectedFitStats st = write_corrected_fit(f.file, f.fit, cf, o);
  CHECK(st.bands == 3);
  CHECK(st.log_rms_after < 0.002);
  BrdfPtr m = load_material_file(cf);
  CHECK(m->band_kind() == BandKind::Rgb);
  CHECK(is_corrected_fit(cf));
  CHECK_FALSE(is_corrected_fit(f.file));
  CHECK_FALSE(is_corrected_fit(f.fit));
  CHECK_THAT(describe_material_file(cf), Catch::Contains("luminance correction of 16 x 16"));
  // unpack: a plain RGL file with the decoded tables
  const std::string plain = dir + "/plain.bsdf";
  unpack_to_rgl(cf, plain);
  CHECK_FALSE(is_corrected_fit(plain));
  const RglTables a = read_rgl_tables(TensorFile(plain)), b = read_corrected_fit(TensorFile(cf));
  CHECK(a.values == b.values);
}

TEST_CASE("corrected fit: bad inputs are refused naming the file, and nothing is written") {
  const std::string dir = test::scratch_dir("corrected_fit_refusals");
  const Fixture f = make_fixture("morpho", false, false, dir);
  const Fixture rgb = make_fixture("glossy", true, false, dir);
  const std::string out = dir + "/out.bsdf";
  CorrectionOptions o;
  auto refused = [&](const std::string& file, const std::string& fit, const std::string& what) {
    std::filesystem::remove(out);
    CHECK_THROWS_WITH(write_corrected_fit(file, fit, out, o), Catch::Contains(what));
    CHECK_FALSE(std::filesystem::exists(out));
  };
  // a pack of the file, and an .fbrdf given as the file
  const std::string pack = dir + "/pack.bsdf";
  pack_rgl_file(f.file, pack, SpectralPackOptions{});
  refused(pack, f.fit, pack + ": already a spectral pack");
  refused(f.fit, f.fit, f.fit + ": not an RGL .bsdf");
  refused(f.file, f.file, f.file + ": not an .fbrdf");
  refused(f.file, rgb.fit, rgb.fit + ": a fit of RGB data");
  o.grid = 17;  // the small preset's data tables are 16 x 16
  refused(f.file, f.fit, "a correction grid of 17 x 17 (it takes 2 .. 16");
  o.grid = 1;
  refused(f.file, f.fit, "a correction grid of 1 x 1");
}

TEST_CASE("corrected fit: malformed files are refused naming the file and the field") {
  const std::string dir = test::scratch_dir("corrected_fit_malformed");
  const Fixture f = make_fixture("morpho", false, false, dir);
  const std::string good = dir + "/good.bsdf";
  CorrectionOptions o;
  o.grid = 4;
  write_corrected_fit(f.file, f.fit, good, o);
  REQUIRE_NOTHROW(read_corrected_fit(TensorFile(good)));
  using Edit = test::FieldEdit;
  auto set_half = [](const char* field, float v) {
    return Edit([=](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
      if (n != field) return;
      const uint16_t h = compress::float_to_half(v);
      std::memcpy(d.data(), &h, 2);
    });
  };
  struct Case {
    const char* name;
    Edit edit;
    const char* message;
  };
  const Case cases[] = {
      {"version 2",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         if (n == "corrected_fit_version") d[0] = std::byte{2};
       }),
       "corrected fit version 2"},
      {"NaN correction", set_half("correction", std::nanf("")), "field 'correction'"},
      {"correction out of range", set_half("correction", 9.f), "outside the log-ratio range"},
      {"negative ndf", set_half("ndf", -1.f), "field 'ndf'"},
      {"ndf in f32",
       Edit([](std::string& n, Dtype& t, std::vector<uint64_t>& s, std::vector<std::byte>& d) {
         if (n != "ndf") return;
         t = Dtype::F32;
         d.resize(d.size() * 2);
         (void)s;
       }),
       "field 'ndf'"},
      {"no fit",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>&) {
         if (n == "fit") n.clear();
       }),
       "'fit'"},
      {"a truncated fit",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>& s, std::vector<std::byte>& d) {
         if (n != "fit") return;
         d.resize(d.size() / 2);
         s[0] = d.size();
       }),
       "(field 'fit')"},
      {"correction of another incidence grid",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>& s, std::vector<std::byte>& d) {
         if (n != "correction") return;
         s[0] -= 1;
         d.resize(d.size() / (s[0] + 1) * s[0]);
       }),
       "field 'correction'"},
      {"huge tables",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         if (n != "tables") return;
         const uint32_t v[2] = {4096, 4096};
         std::memcpy(d.data(), v, 8);
       }),
       "field 'tables'"},
      {"phi_i out of order",
       Edit([](std::string& n, Dtype&, std::vector<uint64_t>&, std::vector<std::byte>& d) {
         if (n != "phi_i") return;
         float v = 3.f;
         std::memcpy(d.data(), &v, 4);
       }),
       "field 'phi_i'"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const std::string bad = dir + "/bad.bsdf";
    rewrite(good, bad, c.edit);
    CHECK_THROWS_WITH(read_corrected_fit(TensorFile(bad)), Catch::Contains(bad) && Catch::Contains(c.message));
    CHECK_THROWS_WITH(load_material_file(bad), Catch::Contains(bad));
  }
  // Truncated files: the tensor file's own reader refuses them, naming the file.
  const auto size = std::filesystem::file_size(good);
  for (uint64_t keep : {uint64_t(16), size / 2, size - 1}) {
    const std::string cut = dir + "/cut.bsdf";
    std::filesystem::copy_file(good, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut, keep);
    CHECK_THROWS_WITH(load_material_file(cut), Catch::Contains(cut));
  }
}
