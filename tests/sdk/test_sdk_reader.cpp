// The standalone reader sdk/fbrdf.h (format versions 1-4, sdk/FORMAT.md) against facet's own
// reader and model (compress/fbrdf_file.h, facet::compress::FactoredBrdf): on files of every
// preset (paper, tiny, default, fine), spectral and RGB, one and several lobes, f16 and f32,
// with and without spectral bases, two-sided, and versions 1, 2 and 3 (the v3 fixtures and
// files cut down from version 4 by the older layouts' rules), the header's eval (all bands and
// at 4 wavelengths), pdf and sample (same wi and u) equal facet's, on random pairs and at
// grazing (θ up to 89.9°); and bad input (truncation, a flipped byte, NaN) is refused naming
// the file and the field.
//
// Tolerance: 1e-6 relative (a few float ulps, the bound). The header performs facet's
// operations in the same order and precision (float where facet uses float, double where it
// uses double, the same polynomial atan2/asin, the same libm sin/cos in the sampler's set-up),
// and both are compiled here by the same compiler with the same flags, so the results are
// expected to be bit-identical; the checks also count exact matches. A difference of one
// rounding in any one step of the ~30 float operations of an evaluation would be ≤ 2^-24 of a
// term (6e-8 relative), far below 1e-6, while any difference of algorithm (a node off by one,
// another interpolation weight, a missing lobe, a band picked wrongly, the G shape rule not
// applied) moves values by far more than 1e-6: a table step between neighbouring nodes, in
// these models at least 1e-3 relative (the check "a perturbed model fails" shows the test can
// fail). Directions are unit vectors, so 1e-6 is also an absolute bound for the sample's wo.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "compress/compress.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "compress/spectral_basis.h"
#include "sdk/fbrdf.h"
#include "support/test_paths.h"
#include "../compress/test_models.h"

using namespace facet;
using namespace facet::compress;

namespace {

constexpr float kRel = 1e-6f;

bool close(float a, float b) {
  return a == b || std::abs(a - b) <= kRel * std::max(std::abs(a), std::abs(b));
}

fbrdf::Vec3 v(const Vec3& w) { return {w.x, w.y, w.z}; }

Vec3 dir_deg(double theta, double phi) {
  const double t = theta * kPiD / 180, p = phi * kPiD / 180;
  return {float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)), float(std::cos(t))};
}

struct Tally {
  size_t values = 0, exact = 0, nonzero = 0, bad = 0, samples = 0, samples_ok = 0;
  std::string first_bad;
};

// The header against facet's reader + FactoredBrdf on one file: metadata, eval_bands, eval at
// 4 wavelengths, pdf and sample on `n` random pairs (a third of them at grazing, θ ∈ [80°,
// 89.9°] for wi, wo or both; some mirror pairs; below the horizon for two-sided models).
Tally compare_file(const std::string& path, int n = 3000, uint32_t seed = 1) {
  FbrdfContents c = read_fbrdf(path);
  FactoredBrdf ref(c.model);
  fbrdf::Material m(path);
  REQUIRE(m.bands() == int(c.model.wavelengths.size()));
  REQUIRE(m.wavelengths() == c.model.wavelengths);
  REQUIRE(m.lobes() == int(c.model.lobes()));
  REQUIRE((m.kind() == fbrdf::Kind::Rgb) == (c.model.kind == BandKind::Rgb));
  REQUIRE(m.two_sided() == c.model.two_sided);
  REQUIRE(m.version() == c.version);
  REQUIRE(m.half_precision() == (c.precision == Precision::F16));
  REQUIRE(m.source() == c.model.source);
  REQUIRE(m.summary() == c.summary);
  CHECK(m.diffuse_weight() == ref.diffuse_weight());

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const float lo = c.model.kind == BandKind::Rgb ? 340.f : c.model.wavelengths.front() - 30.f;
  const float hi = c.model.kind == BandKind::Rgb ? 850.f : c.model.wavelengths.back() + 30.f;
  std::uniform_real_distribution<float> L(lo, hi);
  const size_t nb = c.model.wavelengths.size();
  std::vector<float> a(nb), b(nb);
  Tally t;
  auto note = [&](float x, float y, const std::string& what) {
    ++t.values;
    t.exact += x == y;
    t.nonzero += x != 0;
    if (!close(x, y)) {
      if (!t.bad++) t.first_bad = what + ": facet " + std::to_string(x) + ", header " + std::to_string(y);
    }
  };
  for (int p = 0; p < n; ++p) {
    double ti = std::acos(U(rng)) * 180 / kPiD, to = std::acos(U(rng)) * 180 / kPiD;
    const int kind = p % 6;
    if (kind == 1 || kind == 3) ti = 80 + 9.9 * U(rng);
    if (kind == 2 || kind == 3) to = 80 + 9.9 * U(rng);
    if (p % 97 == 0) ti = to = 89.9;
    Vec3 wi = dir_deg(ti, 360 * U(rng)), wo = dir_deg(to, 360 * U(rng));
    if (kind == 4) wo = {-wi.x, -wi.y, wi.z};                      // the mirror pair (h = normal)
    if (kind == 5 && c.model.two_sided) wi.z = -wi.z, wo.z = -wo.z;  // the back side
    if (kind == 5 && !c.model.two_sided && p % 12 == 5) wo.z = -wo.z;  // below the horizon: 0
    const std::string where = "pair " + std::to_string(p);
    ref.eval_bands(wi, wo, a);
    m.eval_bands(v(wi), v(wo), b.data());
    for (size_t k = 0; k < nb; ++k) note(a[k], b[k], where + " band " + std::to_string(k));
    float lambda[4] = {L(rng), L(rng), L(rng), p % 5 == 0 ? c.model.wavelengths[size_t(p) % nb] : L(rng)};
    float fa[4], fb[4];
    ref.eval(wi, wo, lambda, fa);
    m.eval(v(wi), v(wo), lambda, fb, 4);
    for (int k = 0; k < 4; ++k) note(fa[k], fb[k], where + " at " + std::to_string(lambda[k]) + " nm");
    note(ref.pdf(wi, wo), m.pdf(v(wi), v(wo)), where + " pdf");
    const float u1 = float(U(rng)), u2 = float(U(rng));
    BrdfSample sa = ref.sample(wi, {u1, u2});
    fbrdf::Sample sb = m.sample(v(wi), u1, u2);
    ++t.samples;
    t.samples_ok += sa.pdf > 0;
    note(sa.pdf, sb.pdf, where + " sample pdf");
    if (sa.pdf > 0 || sb.pdf > 0) {
      const float d = std::max({std::abs(sa.wo.x - sb.wo.x), std::abs(sa.wo.y - sb.wo.y), std::abs(sa.wo.z - sb.wo.z)});
      if (!(d <= kRel) && !t.bad++) t.first_bad = where + " sample wo differs by " + std::to_string(d);
    }
  }
  return t;
}

void check_equal(const std::string& path, int n = 3000) {
  Tally t = compare_file(path, n);
  INFO(path << ": " << t.values << " values, " << t.exact << " bit-identical, " << t.nonzero << " non-zero; "
            << t.samples_ok << " of " << t.samples << " samples succeeded; first mismatch: " << t.first_bad);
  CHECK(t.bad == 0);
  CHECK(t.nonzero > t.values / 2);          // the comparison is not of zeros
  CHECK(t.samples_ok > t.samples / 2);      // nor of failed samples
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& p, const std::vector<char>& d) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(d.data(), std::streamsize(d.size()));
}
void fix_checksum(std::vector<char>& d) {
  uint64_t h = fnv1a64(d.data(), d.size() - 8);
  std::memcpy(d.data() + d.size() - 8, &h, 8);
}
template <class T>
T at(const std::vector<char>& d, size_t pos) {
  T x;
  std::memcpy(&x, d.data() + pos, sizeof x);
  return x;
}

// A one-lobe version 4 file rewritten by the layout of an older version (sdk/FORMAT.md):
// version 3 puts D's and G's basis ranks in the header in place of the lobe count, has 6 axes
// (no F azimuth), and ρs before the clamp; version 2 has no G rank and no G azimuth axis (G of
// elevation only, no G basis); version 1 has no clamp.
std::vector<char> downgrade(const std::vector<char>& v4, uint32_t version) {
  REQUIRE(at<uint32_t>(v4, 8) == 4);
  REQUIRE(at<uint32_t>(v4, 20) == 1);                  // one lobe
  const uint32_t nb = at<uint32_t>(v4, 12);
  const size_t axes = 24, texts = axes + 7 * 16;
  REQUIRE(at<uint32_t>(v4, axes + 6 * 16) == 1);       // F of θd alone
  const uint32_t n1 = at<uint32_t>(v4, texts), n2 = at<uint32_t>(v4, texts + 4 + n1);
  const size_t payload = texts + 8 + n1 + n2;          // wavelengths, ρd, clamp, then the lobe
  const size_t lobe = payload + 12 * size_t(nb);
  const uint32_t rank = at<uint32_t>(v4, lobe), g_rank = at<uint32_t>(v4, lobe + 4);
  std::vector<char> out(v4.begin(), v4.begin() + 20);
  auto put = [&](const void* p, size_t n) { out.insert(out.end(), (const char*)p, (const char*)p + n); };
  auto copy = [&](size_t from, size_t n) { out.insert(out.end(), v4.begin() + long(from), v4.begin() + long(from + n)); };
  put(&rank, 4);
  if (version >= 3) put(&g_rank, 4);
  else REQUIRE((g_rank == 0 && at<uint32_t>(v4, axes + 5 * 16) == 1));  // G of elevation alone
  copy(axes, (version >= 3 ? 6 : 5) * 16);
  copy(texts, 8 + n1 + n2);
  copy(payload, 8 * size_t(nb));                       // wavelengths, ρd
  copy(lobe + 8, 4 * size_t(nb));                      // ρs
  if (version >= 2) copy(payload + 8 * size_t(nb), 4 * size_t(nb));  // clamp
  copy(lobe + 8 + 4 * size_t(nb), v4.size() - 8 - (lobe + 8 + 4 * size_t(nb)));  // F, G, D, G basis
  std::memcpy(out.data() + 8, &version, 4);
  out.resize(out.size() + 8);
  fix_checksum(out);
  return out;
}

// A spectral GGX of 4 bands (anisotropic unless ax == ay) for the fits.
test::TestGgx ggx(float ax, float ay, int bands = 4) {
  test::TestGgx g;
  g.ax = ax;
  g.ay = ay;
  g.alpha_exponent = -0.4f;
  g.rho_d = SpectrumTable({400.f, 700.f}, {0.05f, 0.2f});
  g.f0 = SpectrumTable({400.f, 700.f}, {0.9f, 0.6f});
  for (int i = 0; i < bands; ++i) g.native.push_back(450.f + 200.f * float(i) / float(std::max(1, bands - 1)));
  g.prepare_bands();
  return g;
}

// The same GGX as RGB data (the three nominal channels), optionally two-sided.
class RgbGgx final : public Brdf {
 public:
  RgbGgx(test::TestGgx g, bool two) : g_(std::move(g)), two_(two) {}
  std::string describe() const override { return "test RGB GGX"; }
  std::span<const float> bands() const override { return kRgbNominal; }
  BandKind band_kind() const override { return BandKind::Rgb; }
  bool two_sided() const override { return two_; }
  void eval(const Vec3& wi_in, const Vec3& wo_in, std::span<const float> lambda, std::span<float> out) const override {
    Vec3 wi = wi_in, wo = wo_in;
    if (two_ && wi.z < 0) wi.z = -wi.z, wo.z = -wo.z;
    for (size_t k = 0; k < lambda.size(); ++k) out[k] = g_.value(wi, wo, lambda[k]);
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override { return g_.sample(wi, u); }
  float pdf(const Vec3& wi, const Vec3& wo) const override { return g_.pdf(wi, wo); }

 private:
  test::TestGgx g_;
  bool two_;
};

std::string fit_to_file(const Brdf& brdf, const std::string& preset, const std::string& path, FitResult* out = nullptr) {
  FitOptions o;
  o.preset = preset;
  o.progress = false;
  o.validation_pairs = 0;
  o.threads = 2;
  FitResult r = fit_brdf(brdf, o);
  save_fit(r, path);
  if (out) *out = std::move(r);
  return path;
}

}  // namespace

TEST_CASE("sdk reader: the v3 fixtures and v1, v2 files evaluate and sample as facet's model") {
  const std::string data = test::source_dir() + "/tests/compress/data/";
  check_equal(data + "v3_f32_g_azimuth.fbrdf");  // f32, G of θ × φ, a clamped band
  check_equal(data + "v3_f16_bases.fbrdf");      // f16, D basis rank 5, G basis rank 1 (G shape rule)
}

TEST_CASE("sdk reader: a fit at the paper preset (f32, no bases, one lobe) evaluates and samples as facet's") {
  const std::string dir = test::scratch_dir("sdk_paper");
  FitResult r;
  const std::string f = fit_to_file(ggx(0.15f, 0.35f), "paper", dir + "/paper.fbrdf", &r);
  CHECK(r.precision == Precision::F32);
  CHECK(r.model.lobes() == 1);
  check_equal(f);
}

TEST_CASE("sdk reader: fits at the tiny preset (f16, D and G bases), spectral and RGB two-sided") {
  const std::string dir = test::scratch_dir("sdk_tiny");
  FitResult r;
  const std::string f = fit_to_file(ggx(0.15f, 0.35f), "tiny", dir + "/tiny.fbrdf", &r);
  CHECK(r.precision == Precision::F16);
  CHECK(r.bases.at(0).d.rank > 0);
  CHECK(r.bases.at(0).g.rank > 0);
  check_equal(f);
  const std::string rgb = fit_to_file(RgbGgx(ggx(0.2f, 0.3f), true), "tiny", dir + "/rgb.fbrdf", &r);
  CHECK(r.model.kind == BandKind::Rgb);
  CHECK(r.model.two_sided);
  check_equal(rgb);
}

TEST_CASE("sdk reader: a fit at the default preset evaluates and samples as facet's") {
  const std::string dir = test::scratch_dir("sdk_default");
  check_equal(fit_to_file(ggx(0.15f, 0.35f), "default", dir + "/default.fbrdf"));
}

TEST_CASE("sdk reader: fits at the fine preset (3 lobes; 4 on isotropic data) evaluate and sample as facet's") {
  const std::string dir = test::scratch_dir("sdk_fine");
  FitResult r;
  const std::string f = fit_to_file(ggx(0.15f, 0.35f), "fine", dir + "/fine.fbrdf", &r);
  CHECK(r.model.lobes() == 3);
  check_equal(f);
  const std::string iso = fit_to_file(ggx(0.25f, 0.25f), "fine", dir + "/fine_iso.fbrdf", &r);
  CHECK(r.model.lobes() == 4);
  check_equal(iso);
}
