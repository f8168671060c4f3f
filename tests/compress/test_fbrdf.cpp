// The .fbrdf format (compress/fbrdf_file.h): round trips at f32 (exact) and f16 (to its
// stated precision), basis storage, and bad input — truncation at every header byte and in
// the payload, bad magic, version, counts, corrupted checksum, NaN — each a facet::Error
// naming the file and the field, never a crash; and the atomic write.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/half.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;

namespace {
FactoredModel small_model(int bands = 3, int g_azimuth = 1) {
  FactoredModel m;
  m.grid = make_grid(8, 4, 6, 4, 5, true, g_azimuth);
  m.source = "test model";
  for (int b = 0; b < bands; ++b) {
    m.wavelengths.push_back(400.f + 50.f * b);
    BandTables t;
    t.rho_d = 0.1f * b;
    t.rho_s = 1.5f + b;
    for (size_t k = 0; k < m.grid.d_size(); ++k) t.D.push_back(float(1.0 / (1 + k + b)));
    for (int k = 0; k < m.grid.theta_d.n; ++k) t.F.push_back(1.f + 0.25f * k);
    for (int k = 0; k < m.grid.g.n; ++k)
      for (int q = 0; q < g_azimuth; ++q) t.G.push_back(k + 1 == m.grid.g.n ? 0.f : (1.f - 0.2f * k) * (1.f - 0.05f * q * k));
    m.bands.push_back(t);
  }
  return m;
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& p, const std::vector<char>& d, size_t n) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(d.data(), std::streamsize(n));
}
void fix_checksum(std::vector<char>& d) {
  uint64_t h = fnv1a64(d.data(), d.size() - 8);
  std::memcpy(d.data() + d.size() - 8, &h, 8);
}
std::string error_of(const std::string& path) {
  try {
    read_fbrdf(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("fbrdf f32 round trip is exact") {
  std::string dir = test::scratch_dir("fbrdf_f32");
  FactoredModel m = small_model();
  m.bands[1].fr_max = 0.25f;  // a clamped band beside unclamped (+inf) ones
  std::string path = dir + "/m.fbrdf";
  write_fbrdf(path, m, Precision::F32, nullptr, "{\"preset\":\"paper\"}");
  REQUIRE(is_fbrdf(path));
  CHECK(std::filesystem::file_size(path) == fbrdf_size(m, Precision::F32, nullptr, "{\"preset\":\"paper\"}"));
  FbrdfContents c = read_fbrdf(path);
  CHECK(c.model.wavelengths == m.wavelengths);
  CHECK(c.model.source == m.source);
  CHECK(c.summary == "{\"preset\":\"paper\"}");
  for (size_t b = 0; b < m.bands.size(); ++b) {
    CHECK(c.model.bands[b].D == m.bands[b].D);
    CHECK(c.model.bands[b].F == m.bands[b].F);
    CHECK(c.model.bands[b].G == m.bands[b].G);
    CHECK(c.model.bands[b].rho_d == m.bands[b].rho_d);
    CHECK(c.model.bands[b].rho_s == m.bands[b].rho_s);
    CHECK(c.model.bands[b].fr_max == m.bands[b].fr_max);
  }
  CHECK(c.model.grid.theta_h.spacing == Spacing::Sqrt);
  // The clamp is what the model returns at most, band by band.
  FactoredBrdf clamped(c.model), free(small_model());
  Vec3 wi = normalize(Vec3{0.2f, 0.1f, 0.97f}), wo = normalize(Vec3{-0.2f, -0.1f, 0.97f});
  float a[3], b[3];
  clamped.eval_bands(wi, wo, a);
  free.eval_bands(wi, wo, b);
  REQUIRE(b[1] > 0.25f);  // the test point is above the clamp
  CHECK(a[1] == 0.25f);
  CHECK(a[0] == b[0]);
  CHECK(a[2] == b[2]);
  std::string d = describe_fbrdf(path);
  CHECK(d.find("3 (400 - 500 nm)") != std::string::npos);
  CHECK(d.find("preset      paper") != std::string::npos);
  // Written through a temporary renamed into place: nothing but the file is left in the folder.
  CHECK(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()) == 1);
}

TEST_CASE("fbrdf f16 with a basis round-trips to half precision") {
  std::string dir = test::scratch_dir("fbrdf_f16");
  FactoredModel m = small_model(5);
  DBasis basis = fit_d_basis(m.bands, 5, 0.0, true);
  std::string path = dir + "/m.fbrdf";
  write_fbrdf(path, m, Precision::F16, &basis, "");
  FbrdfContents c = read_fbrdf(path);
  CHECK(c.rank == basis.rank);
  for (size_t b = 0; b < m.bands.size(); ++b) {
    auto d = reconstruct_d(basis, b);
    for (size_t k = 0; k < d.size(); ++k) CHECK(c.model.bands[b].D[k] == d[k]);
    for (size_t k = 0; k < m.bands[b].F.size(); ++k)
      // f16 of v/scale with |v/scale| ≤ 1: relative step 2^-11 at worst near the top of a
      // binade, so |error| ≤ 2^-11 · scale.
      CHECK(std::abs(c.model.bands[b].F[k] - m.bands[b].F[k]) <= 0x1p-11f * half_scale(m.bands[b].F));
    // The D basis: rank 5 of 5 bands reproduces D up to the f16 rounding of the rows.
    for (size_t k = 0; k < d.size(); ++k)
      CHECK(std::abs(d[k] - m.bands[b].D[k]) <= 2e-3f * half_scale(m.bands[b].D));
  }
  CHECK(std::filesystem::file_size(path) < fbrdf_size(m, Precision::F32, nullptr, ""));
}

TEST_CASE("half conversion") {
  for (float v : {0.f, 1.f, -2.f, 0.5f, 65504.f, 6.1035156e-05f, 5.9604645e-08f, 0.333333f}) {
    float r = half_to_float(float_to_half(v));
    CHECK(std::abs(r - v) <= std::abs(v) * 0x1p-11f);
  }
  CHECK(std::isinf(half_to_float(float_to_half(1e6f))));
  CHECK(std::isnan(half_to_float(float_to_half(std::numeric_limits<float>::quiet_NaN()))));
  CHECK(half_to_float(float_to_half(1.f + 0x1p-11f)) == 1.f);  // ties to even
  CHECK(half_to_float(float_to_half(3e-8f)) == 5.9604645e-08f);  // rounds up to the smallest subnormal
}

TEST_CASE("fbrdf reader rejects bad input with errors naming the file and field") {
  std::string dir = test::scratch_dir("fbrdf_bad");
  FactoredModel m = small_model();
  std::string good = dir + "/good.fbrdf", bad = dir + "/bad.fbrdf";
  write_fbrdf(good, m, Precision::F32, nullptr, "{}");
  std::vector<char> d = slurp(good);
  SECTION("truncated at every header byte and through the payload") {
    for (size_t n = 0; n < d.size(); n += (n < 160 ? 1 : 37)) {
      spit(bad, d, n);
      std::string e = error_of(bad);
      INFO("truncated to " << n << " bytes: " << e);
      CHECK(e.find(bad) != std::string::npos);
    }
  }
  SECTION("bad magic") {
    d[0] = 'X';
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("magic") != std::string::npos);
    CHECK_FALSE(is_fbrdf(bad));
  }
  SECTION("bad version") {
    d[8] = 9;
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("version 9") != std::string::npos);
  }
  SECTION("absurd band count is refused before allocating") {
    uint32_t n = 0xffffffffu;
    std::memcpy(d.data() + 12, &n, 4);
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("band count") != std::string::npos);
    n = 5000;  // plausible, but the file is far too short for it
    std::memcpy(d.data() + 12, &n, 4);
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("header implies") != std::string::npos);
  }
  SECTION("absurd grid size") {
    uint32_t n = 100000;
    std::memcpy(d.data() + 24, &n, 4);  // θh node count (version 4: after the lobe count)
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("axis theta_h") != std::string::npos);
  }
  SECTION("corrupted payload fails the checksum") {
    d[d.size() - 20] ^= 0x10;
    spit(bad, d, d.size());
    CHECK(error_of(bad).find("checksum") != std::string::npos);
  }
  SECTION("NaN in a table, checksum valid") {
    float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(d.data() + d.size() - 12, &nan, 4);  // last D entry of the last band
    fix_checksum(d);
    spit(bad, d, d.size());
    std::string e = error_of(bad);
    CHECK(e.find("band 2 D") != std::string::npos);
    CHECK(e.find("not finite") != std::string::npos);
  }
  SECTION("negative table entry, checksum valid") {
    float neg = -1.f;
    std::memcpy(d.data() + d.size() - 12, &neg, 4);
    fix_checksum(d);
    spit(bad, d, d.size());
    CHECK(error_of(bad).find(">= 0") != std::string::npos);
  }
  SECTION("missing file") {
    CHECK(error_of(dir + "/none.fbrdf").find("cannot open") != std::string::npos);
  }
}

TEST_CASE("fbrdf writer validates the model and leaves no partial file") {
  std::string dir = test::scratch_dir("fbrdf_write");
  FactoredModel m = small_model();
  m.bands[1].F[2] = std::numeric_limits<float>::infinity();
  std::string path = dir + "/m.fbrdf";
  CHECK_THROWS_AS(write_fbrdf(path, m, Precision::F32, nullptr, ""), Error);
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_THROWS_AS(write_fbrdf(dir + "/no/such/dir/m.fbrdf", small_model(), Precision::F32, nullptr, ""), Error);
}

TEST_CASE("fbrdf: G of elevation and azimuth round-trips") {
  std::string dir = test::scratch_dir("fbrdf_v3");
  FactoredModel m = small_model(3, 4);
  write_fbrdf(dir + "/az.fbrdf", m, Precision::F32, nullptr, "{}");
  FbrdfContents c = read_fbrdf(dir + "/az.fbrdf");
  CHECK(c.model.grid.g_phi.n == 4);
  CHECK(std::filesystem::file_size(dir + "/az.fbrdf") == fbrdf_size(m, Precision::F32, nullptr, "{}"));
  for (size_t b = 0; b < m.bands.size(); ++b) CHECK(c.model.bands[b].G == m.bands[b].G);
  // The azimuth matters in evaluation: the same elevations at the azimuth nodes 22.5° and
  // 67.5° (G columns 0 and 1) differ.
  FactoredBrdf f(c.model);
  float a[3], b[3];
  auto at = [](double phi) { return Vec3{float(0.6 * std::cos(phi)), float(0.6 * std::sin(phi)), 0.8f}; };
  auto mirror = [](Vec3 w) { return Vec3{-w.x, -w.y, w.z}; };
  f.eval_bands(at(kPiD / 8), mirror(at(kPiD / 8)), a);
  f.eval_bands(at(3 * kPiD / 8), mirror(at(3 * kPiD / 8)), b);
  CHECK(a[1] > b[1]);  // column 1 is the lower G

}

// The fixtures in tests/compress/data were written by the version 3 writer (facet at dd59ad2,
// before lobes) from these models: small_model(3, 4) with band 1 clamped at 0.25, f32; and
// small_model(5, 4) at f16 with a D basis of rank 5 and a G basis of rank 1.
TEST_CASE("fbrdf versions 1 to 3, as their writers wrote them, still read") {
  const std::string data = test::source_dir() + "/tests/compress/data/";
  FactoredModel m = small_model(3, 4);
  FbrdfContents c = read_fbrdf(data + "v3_f32_g_azimuth.fbrdf");
  CHECK(c.version == 3);
  CHECK(c.model.lobes() == 1);
  CHECK(c.summary == "{\"preset\":\"v3 fixture\"}");
  REQUIRE(c.model.bands.size() == m.bands.size());
  for (size_t b = 0; b < m.bands.size(); ++b) {
    CHECK(c.model.bands[b].D == m.bands[b].D);
    CHECK(c.model.bands[b].F == m.bands[b].F);
    CHECK(c.model.bands[b].G == m.bands[b].G);
    CHECK(c.model.bands[b].rho_s == m.bands[b].rho_s);
    CHECK(c.model.bands[b].rho_d == m.bands[b].rho_d);
  }
  CHECK(c.model.bands[1].fr_max == 0.25f);
  CHECK(c.model.grid.g_phi.n == 4);

  // Bases: D rebuilt from its rank-5 basis to the f16 rows' precision, G from its rank-1 basis.
  FactoredModel m5 = small_model(5, 4);
  FbrdfContents c5 = read_fbrdf(data + "v3_f16_bases.fbrdf");
  CHECK(c5.version == 3);
  CHECK(c5.rank == 5);
  CHECK(c5.g_rank == 1);
  for (size_t b = 0; b < m5.bands.size(); ++b)
    for (size_t k = 0; k < m5.bands[b].D.size(); ++k)
      CHECK(std::abs(c5.model.bands[b].D[k] - m5.bands[b].D[k]) <= 2e-3f * half_scale(m5.bands[b].D));

  // A version 2 file is a version 3 file of one azimuth node without G's basis rank (the u32
  // after D's) and without the 6th axis: made from a version 3 file by cutting both and
  // setting the version. Written here by the version 3 layout's rules from the v3 fixture's
  // header: its one-node variant is small_model(3, 1).
  std::vector<char> d = slurp(data + "v3_f32_g_azimuth.fbrdf");
  FactoredModel m1 = small_model(3, 1);
  // The fixture has G of 5 × 4 nodes per band; rebuild the payload for one azimuth node.
  const size_t g_rank_at = 8 + 4 + 4 + 4 + 4, axes_at = g_rank_at + 4, sixth = axes_at + 5 * 16;
  std::vector<char> v2(d.begin(), d.begin() + long(g_rank_at));
  v2.insert(v2.end(), d.begin() + long(axes_at), d.begin() + long(sixth));  // 5 axes
  size_t text_at = sixth + 16;
  uint32_t n1, n2;
  std::memcpy(&n1, d.data() + text_at, 4);
  std::memcpy(&n2, d.data() + text_at + 4 + n1, 4);
  const size_t payload_at = text_at + 8 + n1 + n2;
  v2.insert(v2.end(), d.begin() + long(text_at), d.begin() + long(payload_at));
  auto put = [&](float x) { v2.insert(v2.end(), reinterpret_cast<char*>(&x), reinterpret_cast<char*>(&x) + 4); };
  for (float l : m1.wavelengths) put(l);
  for (const auto& t : m1.bands) put(t.rho_d);
  for (const auto& t : m1.bands) put(t.rho_s);
  for (const auto& t : m1.bands) put(t.fr_max);
  for (const auto& t : m1.bands) {
    for (float x : t.F) put(x);
    for (float x : t.G) put(x);
  }
  for (const auto& t : m1.bands)
    for (float x : t.D) put(x);
  v2.resize(v2.size() + 8);
  uint32_t two = 2;
  std::memcpy(v2.data() + 8, &two, 4);
  fix_checksum(v2);
  const std::string dir = test::scratch_dir("fbrdf_v2");
  spit(dir + "/v2.fbrdf", v2, v2.size());
  FbrdfContents old = read_fbrdf(dir + "/v2.fbrdf");
  CHECK(old.version == 2);
  CHECK(old.model.grid.g_phi.n == 1);
  for (size_t b = 0; b < m1.bands.size(); ++b) {
    CHECK(old.model.bands[b].G == m1.bands[b].G);
    CHECK(old.model.bands[b].D == m1.bands[b].D);
  }
  // Version 1: no clamp (every band unclamped).
  std::vector<char> v1 = v2;
  const size_t clamp_pos = (g_rank_at + 5 * 16) + 8 + n1 + n2 + 3 * 4 * 3;  // after wavelengths, ρd, ρs
  v1.erase(v1.begin() + long(clamp_pos), v1.begin() + long(clamp_pos + 12));
  uint32_t one = 1;
  std::memcpy(v1.data() + 8, &one, 4);
  fix_checksum(v1);
  spit(dir + "/v1.fbrdf", v1, v1.size());
  FbrdfContents oldest = read_fbrdf(dir + "/v1.fbrdf");
  CHECK(oldest.version == 1);
  for (size_t b = 0; b < m1.bands.size(); ++b) {
    CHECK(std::isinf(oldest.model.bands[b].fr_max));
    CHECK(oldest.model.bands[b].D == m1.bands[b].D);
  }
}

namespace {
// A model of three lobes: lobe 0 as small_model, the others with their own tables.
FactoredModel three_lobes(int bands, int g_azimuth) {
  FactoredModel m = small_model(bands, g_azimuth);
  for (int k = 1; k < 3; ++k) {
    std::vector<BandTables> lobe = m.bands;
    for (size_t b = 0; b < lobe.size(); ++b) {
      lobe[b].rho_d = 0;
      lobe[b].rho_s = 0.5f * float(k) + 0.1f * float(b);
      for (size_t i = 0; i < lobe[b].D.size(); ++i) lobe[b].D[i] = float(k) / float(1 + (i * (k + 2)) % 7);
      for (size_t i = 0; i < lobe[b].F.size(); ++i) lobe[b].F[i] = float(i + k) / float(lobe[b].F.size() + k);
    }
    m.extra_lobes.push_back(lobe);
  }
  return m;
}
}  // namespace

TEST_CASE("fbrdf version 4: several lobes round-trip, each with its own bases, and evaluate as their sum") {
  std::string dir = test::scratch_dir("fbrdf_lobes");
  FactoredModel m = three_lobes(4, 4);
  write_fbrdf(dir + "/l.fbrdf", m, Precision::F32, std::vector<LobeBases>{}, "{}");
  CHECK(std::filesystem::file_size(dir + "/l.fbrdf") == fbrdf_size(m, Precision::F32, std::vector<LobeBases>{}, "{}"));
  FbrdfContents c = read_fbrdf(dir + "/l.fbrdf");
  CHECK(c.version == 4);
  REQUIRE(c.model.lobes() == 3);
  for (size_t k = 0; k < 2; ++k)
    for (size_t b = 0; b < 4; ++b) {
      CHECK(c.model.extra_lobes[k][b].D == m.extra_lobes[k][b].D);
      CHECK(c.model.extra_lobes[k][b].F == m.extra_lobes[k][b].F);
      CHECK(c.model.extra_lobes[k][b].G == m.extra_lobes[k][b].G);
      CHECK(c.model.extra_lobes[k][b].rho_s == m.extra_lobes[k][b].rho_s);
    }
  // The sum: each lobe alone, added, is the model.
  Vec3 wi = normalize(Vec3{0.3f, 0.1f, 0.9f}), wo = normalize(Vec3{-0.2f, -0.15f, 0.8f});
  float whole[4], part[4], sum[4] = {0, 0, 0, 0};
  FactoredBrdf(c.model).eval_bands(wi, wo, whole);
  for (size_t k = 0; k < 3; ++k) {
    FactoredModel one = c.model;
    one.extra_lobes.clear();
    if (k > 0)
      for (size_t b = 0; b < 4; ++b) {
        BandTables t = c.model.extra_lobes[k - 1][b];
        t.rho_d = k == 0 ? t.rho_d : 0.f;
        t.fr_max = one.bands[b].fr_max;
        one.bands[b] = t;
      }
    FactoredBrdf(one).eval_bands(wi, wo, part);
    for (int b = 0; b < 4; ++b) sum[b] += part[b];
  }
  for (int b = 0; b < 4; ++b) CHECK(whole[b] == Approx(sum[b]).epsilon(1e-6));

  // f16 with a D and a G basis per lobe: the file smaller, every lobe rebuilt from its own.
  std::vector<LobeBases> bases(3);
  for (size_t k = 0; k < 3; ++k) {
    const auto& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    std::vector<std::vector<float>> ds, gs;
    for (const auto& t : lobe) ds.push_back(t.D), gs.push_back(t.G);
    bases[k].d = fit_table_basis(ds, 2, 0.0, true);
    bases[k].g = fit_table_basis(gs, 1, 0.0, true);
  }
  write_fbrdf(dir + "/b.fbrdf", m, Precision::F16, bases, "");
  CHECK(std::filesystem::file_size(dir + "/b.fbrdf") == fbrdf_size(m, Precision::F16, bases, ""));
  CHECK(std::filesystem::file_size(dir + "/b.fbrdf") < std::filesystem::file_size(dir + "/l.fbrdf"));
  FbrdfContents cb = read_fbrdf(dir + "/b.fbrdf");
  REQUIRE(cb.lobe_ranks.size() == 3);
  for (size_t k = 0; k < 3; ++k) {
    CHECK(cb.lobe_ranks[k].first == bases[k].d.rank);
    CHECK(cb.lobe_ranks[k].second == bases[k].g.rank);
    const auto& lobe = k == 0 ? cb.model.bands : cb.model.extra_lobes[k - 1];
    for (size_t b = 0; b < 4; ++b) CHECK(lobe[b].D == reconstruct_d(bases[k].d, b));
  }
  // A lobe count out of range, and bases that do not match the lobes, are refused by name.
  std::vector<char> d = slurp(dir + "/l.fbrdf");
  uint32_t many = 99;
  std::memcpy(d.data() + 20, &many, 4);
  spit(dir + "/bad.fbrdf", d, d.size());
  CHECK(error_of(dir + "/bad.fbrdf").find("lobe count 99") != std::string::npos);
  std::vector<LobeBases> two(2);
  CHECK_THROWS_WITH(write_fbrdf(dir + "/x.fbrdf", m, Precision::F32, two, ""), Catch::Contains("2 lobes' spectral bases"));
}

TEST_CASE("fbrdf with a G basis: G rebuilt in the fit's shape, the file smaller") {
  std::string dir = test::scratch_dir("fbrdf_gbasis");
  FactoredModel m = small_model(6, 4);
  // Bands whose G differ by a smooth factor: rank 2 holds them.
  for (size_t b = 0; b < m.bands.size(); ++b)
    for (size_t i = 0; i < m.bands[b].G.size(); ++i) m.bands[b].G[i] *= 1.f - 0.02f * float(b) * float(i % 4) / 4.f;
  for (auto& t : m.bands) project_g_shape(t.G, m.grid);
  std::vector<std::vector<float>> gs;
  for (const auto& t : m.bands) gs.push_back(t.G);
  DBasis gb = fit_table_basis(gs, 4, 1e-4, false);
  REQUIRE(gb.rank >= 1);
  REQUIRE(gb.rank < 6);
  FactoredModel stored = m;
  for (size_t b = 0; b < m.bands.size(); ++b) {
    stored.bands[b].G = reconstruct_d(gb, b);
    project_g_shape(stored.bands[b].G, m.grid);
  }
  write_fbrdf(dir + "/g.fbrdf", stored, Precision::F32, nullptr, "{}", &gb);
  write_fbrdf(dir + "/plain.fbrdf", m, Precision::F32, nullptr, "{}");
  CHECK(std::filesystem::file_size(dir + "/g.fbrdf") == fbrdf_size(stored, Precision::F32, nullptr, "{}", &gb));
  CHECK(std::filesystem::file_size(dir + "/g.fbrdf") < std::filesystem::file_size(dir + "/plain.fbrdf"));
  FbrdfContents c = read_fbrdf(dir + "/g.fbrdf");
  CHECK(c.g_rank == gb.rank);
  for (size_t b = 0; b < m.bands.size(); ++b) {
    CHECK(c.model.bands[b].G == stored.bands[b].G);  // the reader rebuilds what the writer had
    for (size_t i = 0; i < m.bands[b].G.size(); ++i) CHECK(c.model.bands[b].G[i] == Approx(m.bands[b].G[i]).margin(1e-3));
  }
}

TEST_CASE("fbrdf version 8: F, G and Q held by bases with f16 coefficients round-trip exactly, and a bad rank or any cut is refused") {
  std::string dir = test::scratch_dir("fbrdf_v8");
  FactoredModel m = three_lobes(7, 1);
  for (size_t b = 0; b < m.bands.size(); ++b)  // a diffuse shape that dims toward grazing, per band
    for (int i = 0; i < m.grid.g.n; ++i) m.bands[b].Q.push_back(1.f - (0.3f + 0.05f * float(b)) * float(i) / float(m.grid.g.n));
  for (size_t b = 0; b < m.bands.size(); ++b) m.bands[b].rho_d = 0.02f + 0.013f * float(b);  // ρd of no f16 exact value
  // Per lobe: D rank 2, F rank 2, G rank 1; Q rank 2; coefficients rounded as version 8 stores them.
  std::vector<LobeBases> bases(3);
  for (size_t k = 0; k < 3; ++k) {
    const auto& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    std::vector<std::vector<float>> ds, fs, gs, qs;
    for (const auto& t : lobe) ds.push_back(t.D), fs.push_back(t.F), gs.push_back(t.G), qs.push_back(t.Q);
    bases[k].d = fit_table_basis(ds, 2, 0.0, true, false, true);
    bases[k].f = fit_table_basis(fs, 2, 0.0, true, false, true);
    bases[k].g = fit_table_basis(gs, 1, 0.0, true, false, true);
    if (k == 0) bases[k].q = fit_table_basis(qs, 2, 0.0, true, false, true);
  }
  // Every coefficient is an f16 value of its row's column (the writer's vec then stores it exactly).
  for (const auto& lb : bases)
    for (const DBasis* b : {&lb.d, &lb.f, &lb.g})
      for (int i = 0; i < b->rank; ++i) {
        std::vector<float> col, q;
        for (size_t band = 0; band < 7; ++band) col.push_back(b->coeffs[band * size_t(b->rank) + size_t(i)]);
        q = col;
        quantise_half(q);
        CHECK(q == col);
      }
  const std::string f = dir + "/v8.fbrdf";
  write_fbrdf(f, m, Precision::F16, bases, "{}");
  CHECK(std::filesystem::file_size(f) == fbrdf_size(m, Precision::F16, bases, "{}"));
  FbrdfContents c = read_fbrdf(f);
  CHECK(c.version == 8);
  CHECK(c.q_rank == 2);
  REQUIRE(c.lobe_f_ranks.size() == 3);
  for (size_t k = 0; k < 3; ++k) {
    CHECK(c.lobe_f_ranks[k] == 2);
    CHECK(c.lobe_ranks[k].first == 2);
    CHECK(c.lobe_ranks[k].second == 1);
    const auto& lobe = k == 0 ? c.model.bands : c.model.extra_lobes[k - 1];
    const auto& given = k == 0 ? m.bands : m.extra_lobes[k - 1];
    std::vector<float> rho_s;
    for (const auto& t : given) rho_s.push_back(t.rho_s);
    quantise_half(rho_s);  // ρs: one f16 vector over the bands
    for (size_t b = 0; b < 7; ++b) {
      CHECK(lobe[b].D == reconstruct_d(bases[k].d, b));
      CHECK(lobe[b].F == reconstruct_d(bases[k].f, b));
      std::vector<float> g = reconstruct_d(bases[k].g, b);
      project_g_shape(g, c.model.grid);
      CHECK(lobe[b].G == g);
      CHECK(lobe[b].rho_s == rho_s[b]);
      if (k == 0) CHECK(lobe[b].Q == reconstruct_d(bases[0].q, b));
    }
  }
  std::vector<float> rho_d;
  for (const auto& t : m.bands) rho_d.push_back(t.rho_d);
  quantise_half(rho_d);
  for (size_t b = 0; b < 7; ++b) CHECK(c.model.bands[b].rho_d == rho_d[b]);
  CHECK(c.model.bands[3].rho_d != m.bands[3].rho_d);  // rounded: the check above can tell
  // The bases take fewer bytes than the tables of the 7 bands would (version 6, per band).
  write_fbrdf(dir + "/v6.fbrdf", m, Precision::F16, std::vector<LobeBases>{}, "{}");
  CHECK(read_fbrdf(dir + "/v6.fbrdf").version == 6);
  CHECK(std::filesystem::file_size(f) < std::filesystem::file_size(dir + "/v6.fbrdf"));
  // f32: the same layout, every value as given.
  write_fbrdf(dir + "/v8f32.fbrdf", m, Precision::F32, bases, "{}");
  FbrdfContents c32 = read_fbrdf(dir + "/v8f32.fbrdf");
  CHECK(c32.version == 8);
  CHECK(c32.model.bands[3].rho_d == m.bands[3].rho_d);
  CHECK(c32.model.extra_lobes[1][5].F == reconstruct_d(bases[2].f, 5));
  // A rank above the band count is refused by name: Q's rank sits after the wavelengths, ρd's
  // vector and the clamps, behind the header, the empty narrowing table and the two texts.
  std::vector<char> d = slurp(f);
  const size_t q_rank_at = 136 + 4 + 4 + m.source.size() + 4 + 2 + 7 * 4 + (4 + 7 * 2) + 7 * 4 + 4;
  uint32_t q_rank;
  std::memcpy(&q_rank, d.data() + q_rank_at, 4);
  REQUIRE(q_rank == 2);
  uint32_t big = 99;
  std::memcpy(d.data() + q_rank_at, &big, 4);
  fix_checksum(d);
  spit(dir + "/bad.fbrdf", d, d.size());
  CHECK(error_of(dir + "/bad.fbrdf").find("diffuse shape's basis rank is 99") != std::string::npos);
  // Every cut of the file is refused, naming it.
  d = slurp(f);
  for (size_t n = 0; n < d.size(); ++n) {
    spit(dir + "/cut.fbrdf", d, n);
    const std::string e = error_of(dir + "/cut.fbrdf");
    if (e.find("cut.fbrdf") == std::string::npos) FAIL_CHECK("a cut at " << n << " bytes read: '" << e << "'");
  }
}
