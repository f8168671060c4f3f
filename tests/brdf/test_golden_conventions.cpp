// Golden values for the conventions facet reads and computes, derived by hand from the formats'
// definitions (REFERENCES.md §1–§3) — not by facet writing something and reading it back:
//  - Rusinkiewicz (θh, φh, θd, φd) of a few (wi, wo), in closed form;
//  - MERL lookups: a .binary written byte by byte here (3 × i32 dims, then all red, all green,
//    all blue doubles), looked up at pairs whose bins are worked out below, with the channel
//    scales 1/1500, 1.15/1500, 1.66/1500 of MERL's BRDFRead.cpp;
//  - RGL evaluation of a tiny tensor file written byte by byte here, whose tables are linear (or
//    bilinear) in the unit square so that fr = spectra(u)·ndf(u)/(4·σ(u_wi)·cos θo) has a closed
//    form at hand-picked pairs.
// Float tolerances: directions and angles carry a few ulp (6e-8) through a handful of
// operations, amplified by acos near small angles (1/sin θ ≤ 6 here): ~1e-6; 1e-5 is used,
// while a convention error (an axis swapped, a sign, φd not folded, a wrong channel or scale)
// moves the values by 1e-2 or more.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "brdf/angles.h"
#include "brdf/measured_file.h"
#include "brdf/merl/merl_brdf.h"
#include "support/test_paths.h"

using namespace facet;

namespace {

constexpr double kTolRad = 1e-5;

Vec3 v3(double x, double y, double z) { return {float(x), float(y), float(z)}; }

void check_angles(const Vec3& wi, const Vec3& wo, double th, double ph, double td, double pd) {
  HalfDiff a = dirs_to_half_diff(wi, wo);
  CHECK(a.theta_h == Approx(th).margin(kTolRad));
  CHECK(a.phi_h == Approx(ph).margin(kTolRad));
  CHECK(a.theta_d == Approx(td).margin(kTolRad));
  CHECK(a.phi_d == Approx(pd).margin(kTolRad));
}

}  // namespace

TEST_CASE("golden: Rusinkiewicz angles of hand-derived pairs") {
  // h = normalize(wi + wo), θh = acos h_z, φh = atan2(h_y, h_x); d = R_y(−θh)·R_z(−φh)·wi,
  // θd = acos d_z, φd = atan2(d_y, d_x). R_z(−φ)·v = (c·x + s·y, −s·x + c·y, z) and
  // R_y(−θ)·v = (c·x − s·z, y, s·x + c·z) with c, s the cosine and sine of φ or θ.
  SECTION("wi at 60 deg in the xz-plane, wo the normal") {
    // wi = (√3/2, 0, 1/2), wo = (0, 0, 1): wi + wo = (√3/2, 0, 3/2), length √3, so
    // h = (1/2, 0, √3/2): θh = 30°, φh = 0. R_y(−30°)·wi = (3/4 − 1/4, 0, √3/4 + √3/4)
    // = (1/2, 0, √3/2): θd = 30°, φd = 0.
    check_angles(v3(std::sqrt(3.0) / 2, 0, 0.5), v3(0, 0, 1), kPiD / 6, 0, kPiD / 6, 0);
  }
  SECTION("a mirror pair in the yz-plane") {
    // wi = (0, √3/2, 1/2), wo = (0, −√3/2, 1/2): h = (0, 0, 1), θh = 0, φh = atan2(0, 0) = 0;
    // d = wi: θd = 60°, φd = 90°.
    check_angles(v3(0, std::sqrt(3.0) / 2, 0.5), v3(0, -std::sqrt(3.0) / 2, 0.5), 0, 0, kPiD / 3, kPiD / 2);
  }
  SECTION("wi = (1, 2, 2)/3, wo = (0, 3, 4)/5: no symmetry") {
    // wi + wo = (5, 19, 22)/15, |(5, 19, 22)| = √870: h = (5, 19, 22)/√870, θh = acos(22/√870),
    // φh = atan2(19, 5). R_z(−φh) with c = 5/√386, s = 19/√386 (5² + 19² = 386):
    //   wi → (43, −9, 2·√386)/(3√386) = (43/(3√386), −3/√386, 2/3).
    // R_y(−θh) with cos θh = 22/√870, sin θh = √386/√870 (870 − 22² = 386):
    //   x = (22·43 − 2·386)/(3√870·√386) = 174/(3√(870·386)), y = −3/√386,
    //   z = (43 + 44)/(3√870) = 29/√870 (= wi·h, as it must).
    // θd = acos(29/√870); φd = atan2(y, x) = atan2(−3/√386, 58/√(870·386)) = −atan(3√870/58).
    // (θh 0.728957, φh 1.313473, θd 0.183604, φd −0.990591.)
    check_angles(v3(1 / 3.0, 2 / 3.0, 2 / 3.0), v3(0, 0.6, 0.8), std::acos(22 / std::sqrt(870.0)),
                 std::atan2(19.0, 5.0), std::acos(29 / std::sqrt(870.0)), -std::atan(3 * std::sqrt(870.0) / 58));
    // Swapped: d is the reflection of the above about h (x, y negated), so φd gains π.
    check_angles(v3(0, 0.6, 0.8), v3(1 / 3.0, 2 / 3.0, 2 / 3.0), std::acos(22 / std::sqrt(870.0)),
                 std::atan2(19.0, 5.0), std::acos(29 / std::sqrt(870.0)),
                 kPiD - std::atan(3 * std::sqrt(870.0) / 58));
  }
  SECTION("wi = (2, 1, 2)/3, wo = (0, 3, 4)/5") {
    // wi + wo = (10, 14, 22)/15 ∝ (5, 7, 11), |·| = √195: θh = acos(11/√195), φh = atan2(7, 5).
    // R_z(−φh) (c = 5/√74, s = 7/√74): wi → (17/(3√74), −3/√74, 2/3). R_y(−θh) (cos 11/√195,
    // sin √74/√195): x = (187 − 148)/(3√(74·195)) = 13/√(74·195), z = (17 + 22)/(3√195) = 13/√195.
    // θd = acos(13/√195); φd = atan2(−3/√74, 13/√(74·195)) = −atan(3√195/13).
    // (θh 0.663687, φh 0.950547, θd 0.373792, φd −1.269902.)
    check_angles(v3(2 / 3.0, 1 / 3.0, 2 / 3.0), v3(0, 0.6, 0.8), std::acos(11 / std::sqrt(195.0)),
                 std::atan2(7.0, 5.0), std::acos(13 / std::sqrt(195.0)), -std::atan(3 * std::sqrt(195.0) / 13));
  }
  SECTION("wi = (1, 2, 2)/3, wo = (2, -1, 2)/3: equal elevations") {
    // wi + wo = (1, 1/3, 4/3), ∝ (3, 1, 4), |·| = √26: θh = acos(4/√26), φh = atan2(1, 3).
    // R_z(−φh) (c = 3/√10, s = 1/√10): wi → (5, 5, 2√10)/(3√10); R_y(−θh) (cos 4/√26, sin
    // √10/√26): x = (20/√10 − 2√10)/(3√26) = 0, z = (5 + 8)/(3√26) = 13/(3√26).
    // θd = acos(13/(3√26)), φd = atan2(5/(3√10), 0) = 90°.
    check_angles(v3(1 / 3.0, 2 / 3.0, 2 / 3.0), v3(2 / 3.0, -1 / 3.0, 2 / 3.0), std::acos(4 / std::sqrt(26.0)),
                 std::atan2(1.0, 3.0), std::acos(13 / (3 * std::sqrt(26.0))), kPiD / 2);
  }
}

namespace {

/// A MERL .binary written from REFERENCES.md §2 alone: dims 90, 90, 180 (i32), then every red
/// value, every green, every blue (f64), flat index φd + 180·(θd + 90·θh).
void write_merl_by_hand(const std::string& path, const std::vector<double>& raw) {
  std::ofstream out(path, std::ios::binary);
  int32_t dims[3] = {90, 90, 180};
  out.write(reinterpret_cast<const char*>(dims), sizeof dims);
  out.write(reinterpret_cast<const char*>(raw.data()), std::streamsize(raw.size() * sizeof(double)));
}

/// The stored value of a cell: the same in every channel (so the channel ratios are the scales),
/// and neighbouring cells differ by ≥ 0.2 % in every direction (index ± 1, ± 180, ± 16200).
double raw_value(size_t cell) { return 1.0 + 0.01 * double(cell % 997); }

}  // namespace

TEST_CASE("golden: MERL lookups of a hand-written file, bins and channel scales by hand") {
  const size_t cells = size_t(90) * 90 * 180;
  std::vector<double> raw(3 * cells);
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < cells; ++i) raw[c * cells + i] = raw_value(i);
  // Bins (BRDFRead.cpp): θh → ⌊√(θh/(π/2))·90⌋, θd → ⌊θd/(π/2)·90⌋, φd → +π if negative, then
  // ⌊φd/π·180⌋. The pairs and their angles are those of the Rusinkiewicz case above:
  //  A: wi = (1,2,2)/3, wo = (0,3,4)/5: θh 0.728957 → √(0.464071)·90 = 61.31 → 61;
  //     θd 0.183604 → 10.52 → 10; φd −0.990591 + π = 2.151001 → 123.24 → 123.
  //     Cell 123 + 180·(10 + 90·61) = 990123. The swapped pair has φd = 2.151001: the same cell.
  //  B: wi = (2,1,2)/3, wo = (0,3,4)/5 (second Rusinkiewicz case): θh 0.663687 → √(0.422516)·90
  //     = 58.50 → 58; θd 0.373792 → 21.42 → 21; φd −1.269902 + π = 1.871691 → 107.24 → 107.
  //     Cell 107 + 180·(21 + 90·58) = 943487.
  const size_t cell_a = 990123, cell_b = 943487;
  raw[2 * cells + cell_b] = -1;  // B: no data in blue, so the whole cell is no-data
  std::string dir = test::scratch_dir("golden_merl");
  write_merl_by_hand(dir + "/g.binary", raw);
  BrdfPtr merl = load_measured(dir + "/g.binary");
  REQUIRE(merl->band_kind() == BandKind::Rgb);

  const Vec3 wi = v3(1 / 3.0, 2 / 3.0, 2 / 3.0), wo_a = v3(0, 0.6, 0.8), wi_b = v3(2 / 3.0, 1 / 3.0, 2 / 3.0);
  float rgb[3];
  merl->eval_bands(wi, wo_a, rgb);
  // fr = stored value × 1/1500, 1.15/1500, 1.66/1500 (red, green, blue)
  CHECK(rgb[0] == Approx(raw_value(cell_a) / 1500).epsilon(1e-6));
  CHECK(rgb[1] == Approx(raw_value(cell_a) * 1.15 / 1500).epsilon(1e-6));
  CHECK(rgb[2] == Approx(raw_value(cell_a) * 1.66 / 1500).epsilon(1e-6));
  float swapped[3];
  merl->eval_bands(wo_a, wi, swapped);
  for (int c = 0; c < 3; ++c) CHECK(swapped[c] == rgb[c]);
  CHECK(MerlBrdf::cell_index(wi, wo_a) == long(cell_a));
  CHECK(MerlBrdf::cell_index(wi_b, wo_a) == long(cell_b));
  merl->eval_bands(wi_b, wo_a, rgb);
  CHECK(rgb[0] == 0.f);
  CHECK(rgb[1] == 0.f);
  CHECK(!merl->has_data(wi_b, wo_a));
  CHECK(merl->has_data(wi, wo_a));
}

namespace {

/// A tensor file written from REFERENCES.md §1 alone: magic "tensor_file\0", version 1.0,
/// u32 field count; per field u16 name length, name, u16 ndim, u8 dtype, u64 offset, ndim × u64
/// shape; data blocks row-major, here each padded to 8 bytes.
struct HandTensor {
  struct Field {
    std::string name;
    uint8_t dtype;  // 1 u8, 10 f32
    std::vector<uint64_t> shape;
    std::string bytes;
  };
  std::vector<Field> fields;
  void f32(const std::string& name, std::vector<uint64_t> shape, const std::vector<float>& v) {
    fields.push_back({name, 10, std::move(shape), std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4)});
  }
  void u8(const std::string& name, const std::string& v) { fields.push_back({name, 1, {v.size()}, v}); }
  void write(const std::string& path) const {
    std::string head("tensor_file\0", 12);
    head += char(1);
    head += char(0);
    auto put = [](std::string& s, uint64_t v, int bytes) {
      for (int k = 0; k < bytes; ++k) s += char((v >> (8 * k)) & 0xff);
    };
    put(head, fields.size(), 4);
    size_t header = head.size();
    for (const auto& f : fields) header += 2 + f.name.size() + 2 + 1 + 8 + 8 * f.shape.size();
    uint64_t offset = (header + 7) / 8 * 8;
    std::string data;
    for (const auto& f : fields) {
      put(head, f.name.size(), 2);
      head += f.name;
      put(head, f.shape.size(), 2);
      head += char(f.dtype);
      put(head, offset + data.size(), 8);
      for (uint64_t d : f.shape) put(head, d, 8);
      data += f.bytes;
      data.resize((data.size() + 7) / 8 * 8, '\0');
    }
    head.resize(offset, '\0');
    std::ofstream(path, std::ios::binary) << head << data;
  }
};

}  // namespace

TEST_CASE("golden: RGL evaluation of a hand-written file") {
  // Isotropic (φi = {0}), one θi (0), 2 × 2 tables over the unit square (x = θ: u = √(2θ/π),
  // y = φ: u = (φ + π)/2π; rows are y, row-major [y][x]), bilinear between the corners:
  //   ndf   rows (2, 6), (4, 8)       → D(x, y) = 2 + 4x + 2y
  //   sigma rows (1, 0.5), (1, 0.5)   → σ(x, y) = 1 − x/2
  //   vndf  all 1                     → a uniform warp: invert(u) = u
  //   spectra at 500 nm rows (1, 3), (5, 7)  → V500 = 1 + 2x + 4y
  //           at 600 nm rows (2, 2), (2, 18) → V600 = 2 + 16xy
  // eval (powitacq): u_wm = (u(θm), u(φm − φi)), fr·cos θo = V(invert(u_wm))·D(u_wm)/(4σ(u_wi)).
  HandTensor t;
  t.u8("description", "golden");
  t.f32("theta_i", {1}, {0.f});
  t.f32("phi_i", {1}, {0.f});
  t.f32("ndf", {2, 2}, {2, 6, 4, 8});
  t.f32("sigma", {2, 2}, {1, 0.5f, 1, 0.5f});
  t.f32("vndf", {1, 1, 2, 2}, {1, 1, 1, 1});
  t.f32("luminance", {1, 1, 2, 2}, {1, 1, 1, 1});
  t.f32("spectra", {1, 1, 2, 2, 2}, {1, 3, 5, 7, 2, 2, 2, 18});
  t.f32("wavelengths", {2}, {500.f, 600.f});
  t.u8("jacobian", std::string(1, '\1'));
  std::string dir = test::scratch_dir("golden_rgl");
  t.write(dir + "/g.bsdf");
  BrdfPtr b = load_measured(dir + "/g.bsdf");
  REQUIRE(b->bands().size() == 2);

  struct Pair {
    const char* what;
    Vec3 wi, wo;
    double fr500, fr600;
  };
  const double r2 = std::sqrt(2.0), s16 = std::sin(kPiD / 16), c16 = std::cos(kPiD / 16);
  // wi = spherical(π/4, π/3), wm = spherical(π/8, π/3 + π/2), wo = 2(wi·wm)wm − wi:
  // wi·wm = cos(π/4)·cos(π/8), so wo_z = cos(π/4)·(2cos²(π/8) − 1) = cos²(π/4) = 1/2.
  auto sph = [](double th, double ph) {
    return std::array<double, 3>{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
  };
  auto wi4 = sph(kPiD / 4, kPiD / 3), wm4 = sph(kPiD / 8, kPiD / 3 + kPiD / 2);
  double dot4 = wi4[0] * wm4[0] + wi4[1] * wm4[1] + wi4[2] * wm4[2];
  Vec3 wo4 = v3(2 * dot4 * wm4[0] - wi4[0], 2 * dot4 * wm4[1] - wi4[1], 2 * dot4 * wm4[2] - wi4[2]);
  const double sigma4 = 1 - 0.5 * std::sqrt(0.5);  // u_wi = (√(1/2), 2/3)
  const Pair pairs[] = {
      // wm = spherical(π/8, 0): u_wm = (1/2, 1/2), D = 5, V500 = 4, V600 = 6; u_wi = (0, 1/2),
      // σ = 1; cos θo = 1/√2: fr = V·5/(4/√2).
      {"wo at 45 deg, phi 0", v3(0, 0, 1), v3(1 / r2, 0, 1 / r2), 4 * 5 * r2 / 4, 6 * 5 * r2 / 4},
      // wm = spherical(π/8, π/2): u_wm = (1/2, 3/4), D = 5.5, V500 = 5, V600 = 8.
      {"wo at 45 deg, phi 90", v3(0, 0, 1), v3(0, 1 / r2, 1 / r2), 5 * 5.5 * r2 / 4, 8 * 5.5 * r2 / 4},
      // wm = spherical(π/32, −π/2): u_wm = (√(1/16), 1/4) = (1/4, 1/4), D = 3.5, V500 = 2.5,
      // V600 = 3; cos θo = cos(π/16).
      {"wo at 11.25 deg, phi -90", v3(0, 0, 1), v3(0, -s16, c16), 2.5 * 3.5 / (4 * c16), 3 * 3.5 / (4 * c16)},
      // Relative azimuth φm − φi = π/2: u_wm = (1/2, 3/4) as the second pair; σ(u_wi) = 1 − √(1/2)/2
      // (θi beyond the single θi node: the end slice); cos θo = 1/2.
      {"wi at 45 deg, phi 60", v3(wi4[0], wi4[1], wi4[2]), wo4, 5 * 5.5 / (4 * sigma4 * 0.5),
       8 * 5.5 / (4 * sigma4 * 0.5)},
  };
  CHECK(wo4.z == Approx(0.5).margin(1e-6));
  for (const Pair& p : pairs) {
    INFO(p.what);
    float fr[2];
    b->eval_bands(p.wi, p.wo, fr);
    CHECK(fr[0] == Approx(p.fr500).epsilon(1e-5));
    CHECK(fr[1] == Approx(p.fr600).epsilon(1e-5));
    // 550 nm: half way between the bands.
    CHECK(eval_at(*b, p.wi, p.wo, 550.f) == Approx(0.5 * (p.fr500 + p.fr600)).epsilon(1e-5));
  }
  CHECK(eval_at(*b, v3(0, 0, 1), v3(0.6, 0, -0.8), 500.f) == 0.f);  // below the horizon
}
