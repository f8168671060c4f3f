// The standalone reader sdk/fbrdf.h (format versions 1-5, sdk/FORMAT.md) against facet's own
// reader and model (compress/fbrdf_file.h, facet::compress::FactoredBrdf): on files of every
// preset (paper, tiny, default, fine), spectral and RGB, one and several lobes, f16 and f32,
// with and without spectral bases, two-sided, with a narrowing table (version 5; and the
// glossy stand-in's fit, which measures one), and versions 1, 2 and 3 (the v3 fixtures and
// files cut down from version 4 by the older layouts' rules), the header's eval (all bands and
// at 4 wavelengths), pdf and sample (same wi and u) equal facet's, on random pairs and at
// grazing (θ up to 89.9°); and bad input (truncation, a flipped byte, NaN) is refused naming
// the file and the field.
//
// Tolerance: 1e-6 relative (the bound), and in fact bit-identity: the header performs
// facet's operations in the same order and precision (float where facet uses float, double
// where it uses double, the same polynomial atan2/asin, the same libm sin/cos in the sampler's
// set-up, the same index searches), and both are compiled here by the same compiler with the
// same flags (x86-64 without FMA: no contraction), so each result is the same sequence of
// IEEE-rounded operations. The checks count exact matches too (every run so far: all of them).
// Why 1e-6 is still a meaningful bound: were one operation's rounding to differ (another
// compiler contracting a·b + c, another libm in the set-up), an evaluation's ~30 float operations
// move by at most a few ulps each, i.e. ~30 · 2^-24 ≈ 2e-6 in the worst case and typically a few
// 1e-7; a difference of algorithm (a node off by one, another weight, a lobe or the G shape rule
// missing, the wrong band) moves values by a table step, orders of magnitude more — the test
// "the comparison can fail" shows a change of 1e-5 in one lobe is caught. Directions are unit
// vectors, so 1e-6 is also the absolute bound on the sample's wo. The sample is compared only
// because the same operations give the same wo: a one-ulp difference in the CDF search could
// pick a neighbouring cell, which no tolerance would cover.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "brdf/model_registry.h"
#include "brdf/params.h"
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
// `facet_path`: the file facet reads (default: the same; another: the check must fail).
Tally compare_file(const std::string& path, int n = 3000, uint32_t seed = 1, const std::string& facet_path = "") {
  FbrdfContents c = read_fbrdf(facet_path.empty() ? path : facet_path);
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

std::string fit_to_file(const Brdf& brdf, const std::string& preset, const std::string& path, FitResult* out = nullptr,
                        int lobes = 0) {
  FitOptions o;
  o.preset = preset;
  o.lobes = lobes;  // 0: the preset's (for isotropic data, as many as the selection keeps)
  o.progress = false;
  o.validation_pairs = 0;
  o.threads = 2;
  FitResult r = fit_brdf(brdf, o);
  save_fit(r, path);
  if (out) *out = std::move(r);
  return path;
}

}  // namespace

TEST_CASE("fbrdf.h: the version 3 fixtures evaluate and sample as facet's model") {
  const std::string data = test::source_dir() + "/tests/compress/data/";
  check_equal(data + "v3_f32_g_azimuth.fbrdf");  // f32, G of θ × φ, a clamped band
  check_equal(data + "v3_f16_bases.fbrdf");      // f16, D basis rank 5, G basis rank 1 (G shape rule)
}

TEST_CASE("fbrdf.h: a fit at the paper preset (f32, no bases, one lobe) evaluates and samples as facet's") {
  const std::string dir = test::scratch_dir("sdk_paper");
  FitResult r;
  const std::string f = fit_to_file(ggx(0.15f, 0.35f, 2), "paper", dir + "/paper.fbrdf", &r);
  CHECK(r.precision == Precision::F32);
  CHECK(r.model.lobes() == 1);
  check_equal(f);
}

TEST_CASE("fbrdf.h: fits at the tiny preset (f16, D and G bases), spectral and RGB two-sided") {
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

TEST_CASE("fbrdf.h: a fit at the default preset evaluates and samples as facet's") {
  const std::string dir = test::scratch_dir("sdk_default");
  check_equal(fit_to_file(ggx(0.15f, 0.35f), "default", dir + "/default.fbrdf"));
}

TEST_CASE("fbrdf.h: the glossy stand-in's default fit (narrowing toward grazing, a diffuse shape, F and Q as spectral bases: version 8) evaluates and samples as facet's") {
  const std::string dir = test::scratch_dir("sdk_glossy");
  BrdfPtr glossy = make_model("glossy", ModelParams::parse({}, "test"));
  FitOptions o;
  o.preset = "default";
  o.progress = false;
  o.validation_pairs = 0;
  o.wavelengths = {450.f, 550.f, 650.f};
  FitResult r = fit_brdf(*glossy, o);
  REQUIRE(!r.model.grid.narrowing.empty());
  REQUIRE(r.model.has_diffuse_shape());
  const std::string f = dir + "/glossy.fbrdf";
  save_fit(r, f);
  // Three bands, isotropic: F and Q are held by bases of rank < 3, smaller than per band.
  CHECK(r.bases.at(0).f.rank > 0);
  CHECK(r.bases.at(0).q.rank > 0);
  CHECK(fbrdf::Material(f).version() == 8u);
  check_equal(f);
}

TEST_CASE("fbrdf.h: fits at the fine preset (a residual table, version 7, and 4 lobes on isotropic data) evaluate and sample as facet's") {
  const std::string dir = test::scratch_dir("sdk_fine");
  FitResult r;
  const std::string f = fit_to_file(ggx(0.15f, 0.35f), "fine", dir + "/fine.fbrdf", &r);
  CHECK(r.model.lobes() == 1);
  REQUIRE(!r.model.residual.empty());
  CHECK(fbrdf::Material(f).version() == 7u);
  check_equal(f);
  // Fine's most lobes, asked for (the selection keeps one on a single GGX lobe).
  const std::string iso = fit_to_file(ggx(0.25f, 0.25f), "fine", dir + "/fine_iso.fbrdf", &r, make_preset("fine").isotropic_lobes);
  CHECK(r.model.lobes() == 4);
  REQUIRE(!r.model.residual.empty());
  CHECK(r.model.residual.phi_h.n == 1);  // isotropic: no azimuth in the residual either
  check_equal(iso);
}

namespace {
// A synthetic model with every structural option the format has: K lobes, G of θ × φ, F of
// θd × φd (nf_phi > 1), azimuths over the whole circle (full), two-sided, RGB or spectral, a
// clamp on band 1 that the peak exceeds. Tables smooth and positive, G in the fit's shape.
FactoredModel synthetic(int lobes, int bands, bool rgb, int ng_phi, bool f_phi, bool full, bool two_sided) {
  FactoredModel m;
  m.grid = make_grid(12, 6, 9, 6, 7, true, ng_phi, f_phi);
  if (full) m.grid.phi_h.hi = m.grid.g_phi.hi = 2 * kPi;
  m.kind = rgb ? BandKind::Rgb : BandKind::Spectral;
  m.two_sided = two_sided;
  m.source = "sdk synthetic model";
  for (int b = 0; b < bands; ++b) m.wavelengths.push_back(rgb ? kRgbNominal[b] : 420.f + 60.f * float(b));
  const GridSpec& g = m.grid;
  for (int k = 0; k < lobes; ++k) {
    std::vector<BandTables> lobe{size_t(bands)};
    for (int b = 0; b < bands; ++b) {
      BandTables& t = lobe[size_t(b)];
      t.rho_d = k == 0 ? 0.03f + 0.02f * float(b) : 0.f;
      t.rho_s = 0.4f + 0.1f * float(b) + 0.2f * float(k);
      if (k == 0 && b == 1) t.fr_max = 0.6f;
      const double alpha = 0.15 + 0.2 * k + 0.03 * b;
      for (int i = 0; i < g.theta_h.n; ++i)
        for (int j = 0; j < g.phi_h.n; ++j) {
          const double th = g.theta_h.node(i), ph = g.phi_h.node(j);
          t.D.push_back(float(std::exp(-th * th / (alpha * alpha)) * (1 + 0.3 * std::cos(ph + k)) / alpha));
        }
      for (int i = 0; i < g.theta_d.n; ++i)
        for (int j = 0; j < g.f_phi.n; ++j)
          t.F.push_back(float(0.3 + 0.1 * b + 0.7 * std::pow(g.theta_d.node(i) / (kPiD / 2), 3 + k) * (1 + 0.2 * std::sin(2.0 * j))));
      for (int i = 0; i < g.g.n; ++i)
        for (int j = 0; j < g.g_phi.n; ++j)
          t.G.push_back(float(std::cos(g.g.node(i)) * (1 + 0.1 * std::cos(g.g_phi.node(j) + b))));
      project_g_shape(t.G, g);
    }
    if (k == 0) m.bands = lobe;
    else m.extra_lobes.push_back(lobe);
  }
  return m;
}

// Per lobe: D, G and F bases of the given ranks (0: none), least squares on the f16-stored
// rows, and lobe 0's Q basis; with an F or Q basis (version 8) the coefficients f16 too.
std::vector<LobeBases> bases_of(const FactoredModel& m, int d_rank, int g_rank, bool half, int f_rank = 0, int q_rank = 0) {
  std::vector<LobeBases> out(m.lobes());
  const bool v8 = half && (f_rank || q_rank);
  for (size_t k = 0; k < m.lobes(); ++k) {
    const auto& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    std::vector<std::vector<float>> ds, gs, fs, qs;
    for (const auto& t : lobe) ds.push_back(t.D), gs.push_back(t.G), fs.push_back(t.F), qs.push_back(t.Q);
    if (d_rank) out[k].d = fit_table_basis(ds, d_rank, 0.0, half, false, v8);
    if (g_rank) out[k].g = fit_table_basis(gs, g_rank, 0.0, half, false, v8);
    if (f_rank) out[k].f = fit_table_basis(fs, f_rank, 0.0, half, false, v8);
    if (q_rank && k == 0) out[k].q = fit_table_basis(qs, q_rank, 0.0, half, false, v8);
  }
  return out;
}
}  // namespace

TEST_CASE("fbrdf.h: every structural option (lobes, F of θd × φd, G azimuth, whole circle, two-sided, RGB, bases)") {
  const std::string dir = test::scratch_dir("sdk_synthetic");
  struct Case {
    const char* name;
    int lobes, bands;
    bool rgb;
    int ng_phi;
    bool f_phi, full, two_sided;
    Precision p;
    int d_rank, g_rank;
    bool narrowing = false;  // a narrowing table W(θd) (version 5)
    bool shape = false;      // a diffuse shape Q(θ) (version 6)
    int residual = 0;        // a residual of this rank (version 7)
    int f_rank = 0, q_rank = 0;  // F's and Q's spectral bases (version 8)
  };
  const Case cases[] = {
      {"three_f32", 3, 5, false, 4, true, false, false, Precision::F32, 0, 0},
      {"three_f16_bases", 3, 5, false, 4, true, false, true, Precision::F16, 2, 1},
      {"circle_f16", 2, 4, false, 6, false, true, false, Precision::F16, 3, 0},
      {"rgb_three_f16_bases", 3, 3, true, 4, true, false, true, Precision::F16, 2, 2},
      {"rgb_one_f32", 1, 3, true, 1, false, false, false, Precision::F32, 0, 0},
      {"one_g_basis_f32", 1, 6, false, 8, false, false, false, Precision::F32, 0, 2},
      {"narrowing_two_f16_bases", 2, 4, false, 4, false, false, true, Precision::F16, 2, 1, true},
      {"narrowing_rgb_three_f32", 3, 3, true, 1, true, true, false, Precision::F32, 0, 0, true},
      {"shape_narrowing_f16_bases", 2, 4, false, 4, false, false, true, Precision::F16, 2, 1, true, true},
      {"shape_rgb_one_f32", 1, 3, true, 1, false, false, false, Precision::F32, 0, 0, false, true},
      {"residual_two_f16_bases", 2, 4, false, 4, true, false, true, Precision::F16, 2, 1, false, false, 3},
      {"residual_shape_narrowing_circle_f32", 1, 5, false, 6, false, true, false, Precision::F32, 0, 0, true, true, 2},
      {"residual_rgb_f16", 1, 3, true, 1, false, false, false, Precision::F16, 0, 0, false, false, 1},
      {"v8_f_q_bases_residual_f16", 2, 5, false, 1, false, false, false, Precision::F16, 2, 1, true, true, 2, 2, 2},
      {"v8_f_basis_f_azimuth_rgb_f32", 3, 3, true, 4, true, false, true, Precision::F32, 2, 2, false, false, 0, 1, 0},
      {"v8_q_basis_alone_circle_f16", 1, 6, false, 1, false, true, false, Precision::F16, 0, 0, false, true, 0, 0, 3},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    FactoredModel m = synthetic(c.lobes, c.bands, c.rgb, c.ng_phi, c.f_phi, c.full, c.two_sided);
    if (c.narrowing)  // narrower toward grazing, down to 0.1 (the last θd node)
      for (int j = 0; j < m.grid.theta_d.n; ++j)
        m.grid.narrowing.push_back(float(1.0 - 0.9 * std::pow(m.grid.theta_d.node(j) / (kPiD / 2), 2)));
    if (c.shape)  // a base that dims toward grazing, differently per band
      for (size_t b = 0; b < m.bands.size(); ++b)
        for (int i = 0; i < m.grid.g.n; ++i)
          m.bands[b].Q.push_back(float(std::max(0.0, 1.0 - (0.5 + 0.1 * b) * std::pow(m.grid.g.node(i) / (kPiD / 2), 3))));
    if (c.residual) {  // smooth rows, up to a factor e^±1.2, another mix per band
      ResidualTable& r = m.residual;
      r = residual_axes(m.grid, 5, 3, 4, 3);
      r.rank = c.residual;
      for (int row = 0; row < c.residual; ++row)
        for (int i = 0; i < r.theta_h.n; ++i)
          for (int j = 0; j < r.phi_h.n; ++j)
            for (int k = 0; k < r.theta_d.n; ++k)
              for (int l = 0; l < r.phi_d.n; ++l)
                r.basis.push_back(float(0.4 * std::cos(r.theta_h.node(i) * (1 + row) + r.phi_h.node(j)) +
                                        0.3 * std::sin(r.theta_d.node(k) * 2 + row) * std::cos(r.phi_d.node(l))));
      for (size_t b = 0; b < m.bands.size(); ++b)
        for (int row = 0; row < c.residual; ++row) r.coeffs.push_back(float(1.0 - 0.3 * row + 0.1 * double(b)));
    }
    const std::string f = dir + "/" + c.name + ".fbrdf";
    write_fbrdf(f, m, c.p, bases_of(m, c.d_rank, c.g_rank, c.p == Precision::F16, c.f_rank, c.q_rank),
                "{\"case\":\"synthetic\"}");
    CHECK(fbrdf::Material(f).version() ==
          (c.f_rank || c.q_rank ? 8u : c.residual ? 7u : c.shape ? 6u : c.narrowing ? 5u : 4u));
    CHECK(fbrdf::Material(f).narrowing().size() == (c.narrowing ? size_t(m.grid.theta_d.n) : 0));
    check_equal(f, 2000);
  }
}

TEST_CASE("fbrdf.h: versions 1, 2 and 3 written by their layouts from version 4 files read as facet reads them") {
  const std::string dir = test::scratch_dir("sdk_versions");
  // Version 3: G of θ × φ with a G basis and a D basis, f16; and f32 without bases.
  FactoredModel g4 = synthetic(1, 5, false, 4, false, false, false);
  write_fbrdf(dir + "/a4.fbrdf", g4, Precision::F16, bases_of(g4, 3, 2, true), "{}");
  spit(dir + "/a3.fbrdf", downgrade(slurp(dir + "/a4.fbrdf"), 3));
  write_fbrdf(dir + "/b4.fbrdf", g4, Precision::F32, std::vector<LobeBases>{}, "");
  spit(dir + "/b3.fbrdf", downgrade(slurp(dir + "/b4.fbrdf"), 3));
  // Versions 2 and 1: G of elevation alone; f16 with a D basis, and f32 plain, two-sided.
  FactoredModel e = synthetic(1, 4, false, 1, false, false, true);
  write_fbrdf(dir + "/c4.fbrdf", e, Precision::F16, bases_of(e, 2, 0, true), "{\"v\":2}");
  write_fbrdf(dir + "/d4.fbrdf", e, Precision::F32, std::vector<LobeBases>{}, "");
  for (const char* n : {"c", "d"})
    for (uint32_t v : {2u, 1u}) spit(dir + "/" + n + std::to_string(v) + ".fbrdf", downgrade(slurp(dir + "/" + n + "4.fbrdf"), v));
  for (const char* n : {"a3", "b3", "c2", "c1", "d2", "d1"}) {
    INFO(n);
    const std::string f = dir + "/" + n + ".fbrdf";
    CHECK(fbrdf::Material(f).version() == uint32_t(n[1] - '0'));
    check_equal(f, 2000);
  }
  // Version 1 has no clamp: band 1's clamp of 0.6 is gone, and both readers read +inf.
  float a[4], b[4];
  const Vec3 wi{0, 0, 1};
  fbrdf::Material(dir + "/d1.fbrdf").eval_bands(v(wi), v(wi), a);
  fbrdf::Material(dir + "/d2.fbrdf").eval_bands(v(wi), v(wi), b);
  CHECK(a[1] > 0.6f);
  CHECK(b[1] == 0.6f);
}

TEST_CASE("fbrdf.h: the comparison can fail (a model 1e-5 away is caught)") {
  const std::string dir = test::scratch_dir("sdk_perturbed");
  FactoredModel m = synthetic(3, 4, false, 4, true, false, false);
  write_fbrdf(dir + "/m.fbrdf", m, Precision::F32, std::vector<LobeBases>{}, "");
  for (auto& t : m.extra_lobes[1]) t.rho_s *= 1.f + 1e-5f;  // the third lobe, 1e-5 stronger
  write_fbrdf(dir + "/p.fbrdf", m, Precision::F32, std::vector<LobeBases>{}, "");
  Tally same = compare_file(dir + "/m.fbrdf", 500), other = compare_file(dir + "/p.fbrdf", 500, 1, dir + "/m.fbrdf");
  CHECK(same.bad == 0);
  CHECK(other.bad > 0);
}

namespace {
std::string error_of(const std::string& path) {
  try {
    fbrdf::Material m(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
std::string error_of(const std::string& name, const std::vector<char>& bytes) {
  try {
    fbrdf::Material m(name, bytes.data(), bytes.size());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("fbrdf.h: bad input is refused with an error naming the file and the field") {
  const std::string dir = test::scratch_dir("sdk_bad");
  FactoredModel m = synthetic(2, 3, false, 4, false, false, false);
  const std::string good = dir + "/good.fbrdf", bad = dir + "/bad.fbrdf";
  write_fbrdf(good, m, Precision::F16, bases_of(m, 2, 1, true), "{}");
  const std::vector<char> d = slurp(good);
  REQUIRE(error_of(good).empty());
  SECTION("truncated anywhere") {
    for (size_t n = 0; n < d.size(); n += n < 200 ? 1 : 29) {
      spit(bad, std::vector<char>(d.begin(), d.begin() + long(n)));
      const std::string e = error_of(bad);
      INFO("cut to " << n << " bytes: " << e);
      CHECK(e.find(bad + ": ") == 0);
      CHECK((e.find("truncated") != std::string::npos || e.find("header implies") != std::string::npos ||
             e.find("magic") != std::string::npos));
    }
  }
  SECTION("any one byte flipped (all covered by the checksum, or a field's own check first)") {
    // A file on disk, then every byte of the image in memory (the in-memory constructor).
    std::vector<char> x = d;
    x[d.size() / 2] = char(x[d.size() / 2] ^ 0x01);
    spit(bad, x);
    CHECK(error_of(bad) == bad + ": checksum mismatch (the file is corrupt)");
    size_t checksum = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      x = d;
      x[i] = char(x[i] ^ 0x24);
      const std::string e = error_of("flipped.fbrdf", x);
      INFO("byte " << i << " flipped: " << e);
      CHECK(e.find("flipped.fbrdf: ") == 0);
      checksum += e.find("checksum mismatch") != std::string::npos;
    }
    CHECK(checksum > d.size() / 2);  // the payload's bytes: caught by the checksum
  }
  SECTION("NaN and negative table entries with a valid checksum; header fields out of range") {
    std::vector<char> x = d;
    const float nan = std::numeric_limits<float>::quiet_NaN(), neg = -1.f;
    std::memcpy(x.data() + x.size() - 12, &nan, 4);  // the last lobe's last G basis coefficient
    fix_checksum(x);
    spit(bad, x);
    CHECK(error_of(bad).find("lobe 1 G basis coefficients is not finite") != std::string::npos);
    FactoredModel plain = synthetic(1, 3, false, 1, false, false, false);
    write_fbrdf(good, plain, Precision::F32, std::vector<LobeBases>{}, "");
    x = slurp(good);
    std::memcpy(x.data() + x.size() - 12, &neg, 4);  // the last band's last D entry
    fix_checksum(x);
    spit(bad, x);
    CHECK(error_of(bad).find("band 2 table D[71] = -1 (expected >= 0)") != std::string::npos);
    x = slurp(good);
    uint32_t big = 0xffffffffu;
    std::memcpy(x.data() + 12, &big, 4);
    spit(bad, x);
    CHECK(error_of(bad).find("band count 4294967295") != std::string::npos);
    x = slurp(good);
    x[8] = 9;
    spit(bad, x);
    CHECK(error_of(bad).find("version 9") != std::string::npos);
    x = slurp(good);
    x[0] = 'X';
    spit(bad, x);
    CHECK(error_of(bad).find("bad magic") != std::string::npos);
    CHECK(error_of(dir + "/missing.fbrdf") == dir + "/missing.fbrdf: cannot open file");
  }
}
