// RGL tables whose spectra are held as a basis across bands (RglTables::basis; spectral packs and
// corrected fits loaded for rendering): Warp2D's tables of channels read as a table per channel;
// tables of an exact rank held at that rank evaluate, sample and write as the band-by-band
// tables; a pack loaded as its basis evaluates as its decode; bad basis forms are refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "brdf/angles.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

AcquisitionSettings small_settings() {
  AcquisitionSettings s = acquisition_preset("small", false, false);
  s.progress = false;
  s.description = "basis form test";
  return s;
}

/// An anisotropic gold acquired on the small preset (8 bands), its spectra replaced by an exact
/// rank-2 form: band b of a node = a·p_b + c·q_b with a, c the node's first and last band and
/// p, q two non-negative ramps, so nothing decodes below 0.
RglTables rank2_tables() {
  BrdfPtr gold = make_model("ggx_conductor", ModelParams::parse({"alpha=0.3", "metal=gold"}, "test"));
  RglTables t = acquire_rgl(*gold, small_settings());
  const size_t nb = t.n_bands(), nn = size_t(t.n) * t.n, slices = t.n_phi() * t.n_theta();
  for (size_t s = 0; s < slices; ++s)
    for (size_t j = 0; j < nn; ++j) {
      const float a = t.values[(s * nb) * nn + j], c = t.values[(s * nb + nb - 1) * nn + j];
      for (size_t b = 0; b < nb; ++b) {
        const float x = float(b) / float(nb - 1);
        t.values[(s * nb + b) * nn + j] = a * (1.f - x) + c * (0.2f + x);
      }
    }
  return t;
}

struct Pairs {
  std::vector<Vec3> wi, wo;
};
Pairs random_pairs(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 0.99999994f);
  Pairs p;
  for (size_t i = 0; i < n; ++i) {
    p.wi.push_back(sample_cosine_hemisphere({U(rng), U(rng)}));
    p.wo.push_back(sample_cosine_hemisphere({U(rng), U(rng)}));
  }
  return p;
}

/// Largest |a − b| / max(|b|, floor) of fr over the pairs, at wavelengths inside, between and
/// beyond the bands (400 – 700 nm), and over every band (eval_bands).
double largest_difference(const RglBrdf& a, const RglBrdf& b, const Pairs& p, float floor) {
  const std::vector<float> lambda{380.f, 400.f, 437.5f, 512.f, 550.f, 699.f, 700.f, 760.f};
  std::vector<float> fa(lambda.size()), fb(lambda.size());
  std::vector<float> ba(b.bands().size()), bb(b.bands().size());
  double worst = 0;
  for (size_t i = 0; i < p.wi.size(); ++i) {
    a.eval(p.wi[i], p.wo[i], lambda, fa);
    b.eval(p.wi[i], p.wo[i], lambda, fb);
    for (size_t k = 0; k < lambda.size(); ++k)
      worst = std::max(worst, std::abs(double(fa[k]) - fb[k]) / std::max(std::abs(fb[k]), floor));
    a.eval_bands(p.wi[i], p.wo[i], ba);
    b.eval_bands(p.wi[i], p.wo[i], bb);
    for (size_t k = 0; k < ba.size(); ++k)
      worst = std::max(worst, std::abs(double(ba[k]) - bb[k]) / std::max(std::abs(bb[k]), floor));
  }
  return worst;
}

}  // namespace

TEST_CASE("Warp2D: a table of channels reads as a table per channel", "[rgl][warp]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  const uint32_t w = 5, h = 4, c = 3;
  const std::vector<float> p0{-1.f, 0.f, 2.f}, p1{0.1f, 0.7f};
  const size_t slices = p0.size() * p1.size(), n = size_t(w) * h;
  std::vector<float> together(slices * n * c);
  std::vector<std::vector<float>> apart(c, std::vector<float>(slices * n));
  for (size_t s = 0; s < slices; ++s)
    for (size_t j = 0; j < n; ++j)
      for (uint32_t k = 0; k < c; ++k) {
        const float v = U(rng) - 0.3f;  // negative values too: a basis's coefficients
        together[(s * n + j) * c + k] = v;
        apart[k][s * n + j] = v;
      }
  const Warp2D<2> table(w, h, c, together, {p0, p1});
  std::vector<Warp2D<2>> each;
  for (uint32_t k = 0; k < c; ++k) each.emplace_back(w, h, apart[k], std::array{p0, p1}, Warp2D<2>::Kind::Table);
  CHECK(table.channels() == c);
  for (int i = 0; i < 2000; ++i) {
    // Positions and parameters inside, on and beyond the grids (clamped there).
    const Vec2 pos{U(rng), i % 7 == 0 ? 1.f : U(rng)};
    const float param[2] = {-1.5f + 4.f * U(rng), i % 5 == 0 ? 0.7f : U(rng)};
    float out[c];
    table.eval_channels(pos, param, out);
    for (uint32_t k = 0; k < c; ++k) CHECK(out[k] == Approx(each[k].eval(pos, param)).margin(1e-6));
  }
  CHECK_THROWS_WITH(Warp2D<2>(w, h, c, std::vector<float>(7), {p0, p1}), Catch::Contains("expected"));
}

TEST_CASE("RGL basis form: tables of rank 2 held at rank 2 evaluate, sample and write as the bands do",
          "[rgl][pack]") {
  const RglTables t = rank2_tables();
  RglTables held = t;
  hold_spectra_as_basis(held, 2);
  REQUIRE(held.basis_rank() == 2);
  CHECK(held.values.size() == t.values.size() / t.n_bands() * 2);
  const RglBrdf bands(t, "bands"), basis(held, "basis");
  CHECK(basis.memory_bytes() < bands.memory_bytes());
  const Pairs p = random_pairs(3000, 11);
  // The same linear map but for float rounding: sums of 16 corners times 2 terms, and a basis
  // fitted in double and stored in float (a few ulps of the value, 1e-5 with room).
  float top = 0;
  for (float v : t.values) top = std::max(top, v);
  const float floor = 1e-6f * top;
  CHECK(largest_difference(basis, bands, p, floor) < 1e-5);
  // The sampler and its density do not involve the spectra: the same numbers, bit for bit.
  for (size_t i = 0; i < 500; ++i) {
    const Vec2 u{float(i % 23) / 23.f + 0.01f, float(i % 29) / 29.f + 0.01f};
    const BrdfSample a = basis.sample(p.wi[i], u), b = bands.sample(p.wi[i], u);
    CHECK(a.wo.x == b.wo.x);
    CHECK(a.wo.y == b.wo.y);
    CHECK(a.pdf == b.pdf);
    CHECK(basis.pdf(p.wi[i], p.wo[i]) == bands.pdf(p.wi[i], p.wo[i]));
  }
  // One vector is not enough: the check above can fail.
  RglTables one = t;
  hold_spectra_as_basis(one, 1);
  CHECK(largest_difference(RglBrdf(one, "one"), bands, p, floor) > 1e-2);
  // Expanded, and written (a plain file holds bands), it is the bands again.
  RglTables expanded = held;
  expand_basis(expanded);
  CHECK(expanded.basis.empty());
  REQUIRE(expanded.values.size() == t.values.size());
  double worst = 0;
  for (size_t i = 0; i < t.values.size(); ++i)
    worst = std::max(worst, std::abs(double(expanded.values[i]) - t.values[i]) / std::max(t.values[i], floor));
  CHECK(worst < 1e-5);
  const std::string path = test::scratch_dir("basis_form") + "/written.bsdf";
  write_rgl_file(path, held);
  const RglTables back = read_rgl_tables(TensorFile(path));
  CHECK(back.basis.empty());
  CHECK(back.values == expanded.values);
  // As many vectors as bands (or more) would save nothing: the tables are left as they are.
  RglTables full = t;
  hold_spectra_as_basis(full, int(t.n_bands()));
  CHECK(full.basis.empty());
  CHECK(full.values == t.values);
}

TEST_CASE("RGL basis form: a pack loaded as its basis evaluates as its decode, at a fraction of the memory",
          "[rgl][pack]") {
  BrdfPtr gold = make_model("ggx_conductor", ModelParams::parse({"alpha=0.3", "metal=gold"}, "test"));
  const RglTables t = acquire_rgl(*gold, small_settings());
  const std::string path = test::scratch_dir("basis_form_pack") + "/gold.pack.bsdf";
  SpectralPackOptions o;
  o.rank = 3;
  write_spectral_pack(t, path, o);
  const TensorFile file(path);
  const RglTables decoded = read_spectral_pack(file), kept = read_spectral_pack(file, {}, true);
  CHECK(decoded.basis.empty());
  REQUIRE(kept.basis_rank() == 3);
  CHECK(kept.luminance == decoded.luminance);  // the sampler's table, from the decoded spectra
  const RglBrdf a(kept, "kept"), b(decoded, "decoded");
  CHECK(a.memory_bytes() < b.memory_bytes());
  // Where no node around a pair decodes below 0 the two agree to rounding; where one does, the
  // decode clamped it first, so the basis form (clamping the interpolated sum) is lower there:
  // the clamp of a mean is at most the mean of the clamps.
  const Pairs p = random_pairs(3000, 5);
  const std::vector<float> lambda{400.f, 480.f, 555.f, 690.f};
  std::vector<float> fa(4), fb(4);
  int equal = 0, lower = 0, total = 0;
  for (size_t i = 0; i < p.wi.size(); ++i) {
    a.eval(p.wi[i], p.wo[i], lambda, fa);
    b.eval(p.wi[i], p.wo[i], lambda, fb);
    for (int k = 0; k < 4; ++k, ++total) {
      const double tol = 1e-5 * std::abs(fb[size_t(k)]) + 1e-9;
      if (std::abs(double(fa[size_t(k)]) - fb[size_t(k)]) <= tol) ++equal;
      else if (fa[size_t(k)] < fb[size_t(k)]) ++lower;
    }
  }
  CHECK(equal + lower == total);
  CHECK(equal > 0.99 * total);
  // The loader keeps the basis; a band range keeps the basis's columns for its bands.
  LoadOptions lo;
  lo.lambda_min = 500.f;
  lo.lambda_max = 600.f;
  const RglTables sub = read_spectral_pack(file, lo, true);
  CHECK(sub.n_bands() < t.n_bands());
  CHECK(sub.basis.size() == 3 * sub.n_bands());
  CHECK(sub.values == kept.values);
  const RglBrdf s(sub, "sub");
  std::vector<float> fs(1), fk(1);
  const std::vector<float> l550{550.f};
  for (size_t i = 0; i < 200; ++i) {
    s.eval(p.wi[i], p.wo[i], l550, fs);
    a.eval(p.wi[i], p.wo[i], l550, fk);
    CHECK(fs[0] == fk[0]);
  }
}

TEST_CASE("RGL basis form: malformed basis forms are refused, naming the tables", "[rgl][pack]") {
  RglTables t = rank2_tables();
  hold_spectra_as_basis(t, 2);
  RglTables wrong = t;
  wrong.basis.pop_back();
  CHECK_THROWS_WITH(check_rgl_tables(wrong, "tables X"), Catch::Contains("tables X") && Catch::Contains("basis"));
  wrong = t;
  wrong.values.pop_back();
  CHECK_THROWS_WITH(check_rgl_tables(wrong, "tables X"), Catch::Contains("tables X") && Catch::Contains("spectra"));
  wrong = t;
  wrong.basis[3] = std::nanf("");
  CHECK_THROWS_WITH(check_rgl_tables(wrong, "tables X"), Catch::Contains("tables X"));
  wrong = t;
  wrong.basis.assign(65 * t.n_bands(), 0.f);
  wrong.values.assign(t.n_phi() * t.n_theta() * 65 * t.n * t.n, 0.f);
  CHECK_THROWS_WITH(check_rgl_tables(wrong, "tables X"), Catch::Contains("more than 64"));
  CHECK_THROWS_WITH(RglBrdf(wrong, "tables X"), Catch::Contains("tables X"));
}
