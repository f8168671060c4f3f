// fbrdf.h — a standalone reader and evaluator of facet's compressed BRDF files (.fbrdf), for
// renderers that do not link facet. One header, C++17 standard library only.
//
// Reads every format version facet writes: 1, 2, 3 (one lobe), 4 (one to 16 lobes), 5 (lobes
// with a narrowing table: D looked up at tan θh' = tan θh / W(θd)), 6 (a diffuse shape:
// ρd·Q(θi)·Q(θo)), 7 (a residual: the whole model times exp(r_b(θh', φh, θd, φd))) and 8
// (spectral bases for F and Q too, every basis's coefficients and ρd, ρs as f16 vectors), f32
// or f16 storage, with or without spectral bases (sdk/FORMAT.md is the byte layout).
// It checks what facet's reader checks (compress/fbrdf_file.cpp): magic, version, every count
// against its limits, the size the header implies against the file's size before allocating,
// the FNV-1a 64 checksum, the grid's rules, every value finite and every table ≥ 0; on bad
// input it throws std::runtime_error naming the file and the field.
//
// The model (facet's compress/factored_model.h), per band b and lobe k:
//   fr = min(clamp_b, ρd_b·Q_b(θi)·Q_b(θo) + Σ_k ρs_kb · D_kb(θh, φh) · F_kb(θd[, φd]) · G_kb(θi[, φi]) · G_kb(θo[, φo])
//                               / (cos θi · cos θo))
// (Q ≡ 1 before version 6; Q on G's elevation nodes; from version 7 the sum before the clamp
// times exp(r_b), r_b = Σ_j c_bj·B_j(θh', φh, θd, φd) quadrilinear on the residual's own grid,
// clamped to ±8) in the local frame (z = normal, wi and wo both pointing away from the surface), without the
// cosine factor. The evaluation and the sampler are facet's own algorithm, operation for
// operation in the same float/double arithmetic (facet::compress::FactoredBrdf: make_lookup,
// Axis::lerp, eval_band, eval, build_sampler, sample, pdf), so that the same inputs give the
// same values: the tests in tests/sdk hold the two together.
//
//   fbrdf::Material m("paint.fbrdf");                  // throws std::runtime_error on bad input
//   fbrdf::Vec3 wi{0.3f, 0.f, 0.954f}, wo{-0.3f, 0.f, 0.954f};
//   float f = m.eval(wi, wo, 550.f);                    // one wavelength (nm); or eval(wi, wo, λ[], out[], n)
//   fbrdf::Sample s = m.sample(wi, 0.7f, 0.3f);         // s.wo, s.pdf (pdf 0: no sample) == m.pdf(wi, s.wo)
// (sdk/example.cpp is a whole program.)
//
// Contents, in file order (search for the names):
//   Vec3, Sample, Kind                  the public value types
//   namespace detail                    what the reader and evaluator share:
//     add, sub, dot, normalize, reflect   vector helpers
//     sincos_quarter, atan2_poly,         facet's float trigonometry (brdf/util/fast_trig.h)
//       asin01_poly, theta_of
//     half_to_float, fnv1a64              f16 storage, the checksum
//     rgb_basis                           facet's RGB -> spectrum basis (RGB files at a wavelength)
//     Index, Lerp, Axis, lerp1, lerp2     the grid's axes and their interpolation
//     Bytes, vec_bytes                    the file's bytes, read with bounds checks
//   class Material                      the public interface:
//     constructors                        from a path or from bytes in memory
//     "what the file holds"               bands, wavelengths, lobes, kind, two-sided, ...
//     "evaluation"                        eval_bands, eval (several wavelengths or one)
//     "importance sampling"               sample, pdf, narrowing
//     private: upper, lookup, lobe_term,  the evaluation's steps (facet's FactoredBrdf)
//       residual_rows, band,                (version 7: the residual's rows, its factor in band)
//       band_lerp, eval_d, d_cos_integral,
//       phi_cell, sampling_narrowing, pdf_h
//   Material::build_sampler             the sampler's tables
//   Material::check_residual_axes       the residual's axes' rules (version 7)
//   Material::read_axis, check_grid     the grid as read, and its rules
//   Material::basis, coefficients,      spectral bases (version 8: coefficient vectors),
//     scalars, g_shape,                   per-band scalars, G's shape, a lobe's tables
//     read_lobe_tables
//   Material::read                      the file: header, sizes checked before allocating,
//                                       tables, the model's rules
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fbrdf {

struct Vec3 {
  float x = 0, y = 0, z = 0;
};
struct Sample {
  Vec3 wo;          ///< sampled direction (local frame); meaningless when pdf is 0
  float pdf = 0;    ///< solid-angle density of wo; 0: the sample failed
};
enum class Kind { Spectral, Rgb };

namespace detail {

constexpr float kPi = 3.14159265358979323846f;
constexpr double kPiD = 3.14159265358979323846;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kGrazingCos = 0.01f;  // below it a direction is raised to this cos θ (θ ≈ 89.43°)

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline float dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 normalize(const Vec3& v) {
  float l = std::sqrt(dot(v, v));
  return l > 0 ? Vec3{v.x / l, v.y / l, v.z / l} : Vec3{};
}
inline Vec3 reflect(const Vec3& w, const Vec3& n) {
  float s = 2.f * dot(w, n);
  return {n.x * s - w.x, n.y * s - w.y, n.z * s - w.z};
}

// Float trigonometry of facet's lookup (brdf/util/fast_trig.h): the minimax polynomials of
// Cephes' sinf/cosf (|a| ≤ π/4), atanf and asinf (Moshier 1989), fix-ups as selects.
inline void sincos_quarter(float a, float& s, float& c) {
  float a2 = a * a;
  s = a + a * a2 * (-1.6666654611e-1f + a2 * (8.3321608736e-3f + a2 * -1.9515295891e-4f));
  c = 1.f - 0.5f * a2 + a2 * a2 * (4.166664568298827e-2f + a2 * (-1.388731625493765e-3f + a2 * 2.443315711809948e-5f));
}
inline float atan2_poly(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float t = std::min(ax, ay) / std::max(std::max(ax, ay), 1e-30f);
  const bool big = t > 0.41421356237f;  // tan(π/8): atan t = π/4 + atan((t − 1)/(t + 1))
  const float r = big ? (t - 1.f) / (t + 1.f) : t, z = r * r;
  float a = ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z) * r + r;
  a += big ? 0.78539816340f : 0.f;
  a = ay > ax ? 1.57079632679f - a : a;
  a = x < 0 ? 3.14159265359f - a : a;
  return std::copysign(a, y) + ((x - x) + (y - y));  // NaN in, NaN out
}
inline float asin01_poly(float x) {  // x ∈ [0, 1]
  x = std::min(x, 1.f);
  const bool big = x > 0.5f;  // asin x = π/2 − 2 asin(√((1 − x)/2))
  const float z = big ? 0.5f * (1.f - x) : x * x, s = big ? std::sqrt(z) : x;
  const float p = ((((4.2163199048e-2f * z + 2.4181311049e-2f) * z + 4.5470025998e-2f) * z + 7.4953002686e-2f) * z +
                   1.6666752422e-1f) * z * s + s;
  return big ? 1.57079632679f - 2.f * p : p;
}
// θ of a unit vector, 2·asin(|w − z|/2) (robust at the pole).
inline float theta_of(const Vec3& w) {
  float dx = w.x, dy = w.y, dz = w.z - 1.f;
  return 2.f * asin01_poly(0.5f * std::sqrt(dx * dx + dy * dy + dz * dz));
}

// IEEE binary16 → float (exact).
inline float half_to_float(uint16_t h) {
  uint32_t sign = uint32_t(h & 0x8000u) << 16, e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
  if (e == 0) {
    float f = std::ldexp(float(m), -24);
    return sign ? -f : f;
  }
  uint32_t x = e == 31 ? (sign | 0x7f800000u | (m << 13)) : (sign | ((e + 112) << 23) | (m << 13));
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

inline uint64_t fnv1a64(const char* p, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ uint64_t(static_cast<unsigned char>(p[i]))) * 0x100000001b3ull;
  return h;
}

// The RGB → spectrum basis of facet (brdf/spectrum.h rgb_basis): b_R, b_G, b_B at 360, 365, ...,
// 830 nm, linear in between, end values beyond. Data copied from facet's generated
// brdf/rgb_basis_table.cpp (kBasis; its generator: tools/make_rgb_basis.cpp).
constexpr int kRgbNodes = 95;
constexpr float kRgbBasis[kRgbNodes][3] = {
    {0.0988219455,0,0.901178062}, {0.0978952646,0,0.902104735}, {0.0969107747,0,0.903089225}, {0.0958073437,0,0.904192686},  // 360 nm
    {0.0945169702,0,0.905483007}, {0.0929609761,0,0.907039046}, {0.0910458267,0,0.908954144}, {0.0886586756,0,0.91134131},  // 380 nm
    {0.0856634453,0,0.914336562}, {0.0818999484,0,0.918100059}, {0.0771889985,0,0.922811031}, {0.0713445097,0,0.928655505},  // 400 nm
    {0.0642074794,0,0.935792506}, {0.0557106175,0,0.944289386}, {0.0459825657,0,0.95401746}, {0.0354637653,0,0.96453625},  // 420 nm
    {0.024991326,0,0.975008667}, {0.0158574898,0,0.984142482}, {0.00979571603,0,0.990204275}, {0.00870481133,0.00033199304,0.990963221},  // 440 nm
    {0.00781015586,0.0149179194,0.977271914}, {0.00558480062,0.0508230105,0.943592191}, {0.00263903965,0.109687634,0.887673318}, {0.000468044134,0.189284325,0.81024766},  // 460 nm
    {0,0.285248548,0.714751482}, {0,0.392756581,0.607243419}, {0,0.505804002,0.494195998}, {0,0.617960155,0.382039815},  // 480 nm
    {0,0.723047972,0.276952058}, {0,0.815529764,0.184470236}, {0,0.890926063,0.109073922}, {0,0.946323574,0.0536764227},  // 500 nm
    {0,0.980979264,0.0190207455}, {0,0.996990025,0.00300995749}, {0,1,0}, {0,1,0},  // 520 nm
    {0,1,0}, {0,1,0}, {0,1,0}, {0,1,0},  // 540 nm
    {0,0.992841601,0.00715838093}, {0.00715248054,0.970723927,0.0221235715}, {0.0407255217,0.922705173,0.0365692936}, {0.107929096,0.846056938,0.0460139811},  // 560 nm
    {0.207196072,0.743986189,0.0488177091}, {0.330952376,0.623698831,0.0453488268}, {0.468090445,0.494657785,0.0372517705}, {0.60620755,0.36700657,0.0267858785},  // 580 nm
    {0.733455181,0.250266552,0.0162782967}, {0.840069115,0.152251691,0.00767920772}, {0.919619322,0.0781844929,0.00219618576}, {0.969983101,0.0300169121,0},  // 600 nm
    {0.994043052,0.00595694734,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 620 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 640 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 660 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 680 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 700 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 720 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 740 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 760 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 780 nm
    {1,0,0}, {1,0,0}, {1,0,0}, {1,0,0},  // 800 nm
    {1,0,0}, {1,0,0}, {1,0,0},  // 820 nm
};
constexpr float kRgbNominal[3] = {610.f, 550.f, 465.f};  // the R, G, B bands' labels in a file
inline void rgb_basis(float lambda, float out[3]) {
  float x = (lambda - 360.f) * (1.f / 5.f);
  if (!(x > 0.f)) x = 0.f;
  int i = std::min(int(x), kRgbNodes - 2);
  float t = std::min(x - float(i), 1.f);
  for (int k = 0; k < 3; ++k) out[k] = (1.f - t) * kRgbBasis[i][k] + t * kRgbBasis[i + 1][k];
}

// Which interval of ascending values holds x: the largest i in [0, n − 2] with v[i] ≤ x (0
// below v[0], for NaN or fewer than two values), the answer of a binary search, in O(1): a
// uniform grid of cells over [v0, v_last] records where each cell starts, and a query steps
// from there against the values themselves (facet's brdf/util/interval_index.h).
class Index {
 public:
  Index() = default;
  explicit Index(std::vector<float> v) : v_(std::move(v)) {
    const size_t n = v_.size();
    if (n < 2 || !(v_.back() > v_.front())) return;
    cells_ = uint32_t(std::min<size_t>(4 * n, 1u << 16));
    inv_ = float(cells_) / (v_.back() - v_.front());
    start_.resize(cells_);
    uint32_t i = 0;
    for (uint32_t c = 0; c < cells_; ++c) {
      const float edge = v_.front() + float(c) / inv_;
      while (i + 2 < n && v_[i + 1] <= edge) ++i;
      start_[c] = i;
    }
  }
  int operator()(float x) const {
    const uint32_t n = uint32_t(v_.size());
    if (n < 2 || !(x >= v_[0])) return 0;
    if (x >= v_[n - 2]) return int(n - 2);
    uint32_t i = cells_ ? start_[std::min(uint32_t((x - v_[0]) * inv_), cells_ - 1)] : 0;
    while (i > 0 && v_[i] > x) --i;
    while (i + 2 < n && v_[i + 1] <= x) ++i;
    return int(i);
  }
  const std::vector<float>& values() const { return v_; }

 private:
  std::vector<float> v_;
  std::vector<uint32_t> start_;
  uint32_t cells_ = 0;
  float inv_ = 0;
};

struct Lerp {  // value = (1 − t)·table[i0] + t·table[i1]
  int i0 = 0, i1 = 0;
  float t = 0;
};

// One axis of the grid (facet compress/grid.h): n nodes over [lo, hi], uniform or with θ = lo +
// (hi − lo)·u² (sqrt), at cell centres or at both ends; linear in the axis's coordinate u;
// periodic axes (period hi − lo, uniform cell centres) wrap.
struct Axis {
  int n = 1;
  float lo = 0, hi = 1;
  bool sqrt = false, endpoints = false, periodic = false;

  double to_u(double x) const {
    double s = (x - lo) / (double(hi) - lo);
    return sqrt ? std::sqrt(std::max(0.0, s)) : s;
  }
  double to_x(double u) const { return lo + (double(hi) - lo) * (sqrt ? u * u : u); }
  double node(int i) const { return endpoints ? (n <= 1 ? lo : to_x(double(i) / (n - 1))) : to_x((i + 0.5) / n); }
  void cell_edges(int i, double& a, double& b) const {
    if (endpoints) {
      double h = n <= 1 ? 1.0 : 1.0 / (n - 1);
      a = to_x(std::max(0.0, (i - 0.5) * h));
      b = to_x(std::min(1.0, (i + 0.5) * h));
    } else {
      a = to_x(double(i) / n);
      b = to_x(double(i + 1) / n);
    }
  }
  Lerp lerp(float x) const {
    Lerp r;
    if (n <= 1 || !std::isfinite(x)) return r;
    if (periodic) {
      double period = double(hi) - lo, s = double(x) - lo;
      const double q = s / period;
      if (std::abs(q) < 1073741824.0) s -= period * std::floor(q);  // exact while q < 2^30
      else s = std::fmod(s, period);
      if (s < 0) s += period;
      if (s >= period) s -= period;
      double c = s / period * n - 0.5;
      if (c < 0) c += n;
      r.i0 = std::min(int(c), n - 1);
      r.i1 = r.i0 + 1 < n ? r.i0 + 1 : 0;
      r.t = float(std::clamp(c - r.i0, 0.0, 1.0));
      return r;
    }
    double u = to_u(std::clamp(double(x), double(lo), double(hi)));
    double c = endpoints ? u * (n - 1) : u * n - 0.5;
    if (c <= 0) return r;
    if (c >= n - 1) {
      r.i0 = r.i1 = n - 1;
      return r;
    }
    r.i0 = int(c);
    r.i1 = r.i0 + 1;
    r.t = float(c - r.i0);
    return r;
  }
};

inline float lerp1(const float* t, const Lerp& l) { return (1 - l.t) * t[l.i0] + l.t * t[l.i1]; }
inline float lerp2(const float* T, int n2, const Lerp& a, const Lerp& b) {
  float u = (1 - b.t) * T[a.i0 * n2 + b.i0] + b.t * T[a.i0 * n2 + b.i1];
  float v = (1 - b.t) * T[a.i1 * n2 + b.i0] + b.t * T[a.i1 * n2 + b.i1];
  return (1 - a.t) * u + a.t * v;
}

// The file's bytes and a cursor; every read is bounds-checked and names its field.
struct Bytes {
  std::string path;
  std::vector<char> data;
  size_t pos = 0;

  template <class... A>
  [[noreturn]] void fail(const A&... a) const {
    std::ostringstream s;
    s << path << ": ";
    (s << ... << a);
    throw std::runtime_error(s.str());
  }
  void need(size_t n, const std::string& field) const {
    if (data.size() - pos < n)
      fail("truncated at byte ", pos, " reading ", field, " (", n, " bytes needed, ", data.size() - pos, " left)");
  }
  template <class T>
  T get(const std::string& field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  float finite(const std::string& field) {
    float v = get<float>(field);
    if (!std::isfinite(v)) fail("field ", field, " is not finite (", v, ")");
    return v;
  }
  // A stored vector: n f32, or (f16) one f32 scale > 0 and n halves of value/scale.
  void vec(float* out, size_t n, bool half, const std::string& field) {
    need(half ? 4 + 2 * n : 4 * n, field);
    float s = 1;
    if (half) {
      s = get<float>(field);
      if (!std::isfinite(s) || !(s > 0)) fail(field, " scale is ", s, " (expected finite, > 0)");
    }
    for (size_t k = 0; k < n; ++k) {
      float x = half ? half_to_float(get<uint16_t>(field)) * s : get<float>(field);
      if (!std::isfinite(x)) fail(field, "[", k, "] is not finite");
      out[k] = x;
    }
  }
};

inline uint64_t vec_bytes(uint64_t n, bool half) { return half ? 4 + 2 * n : 4 * n; }

}  // namespace detail

/// A compressed material read from an .fbrdf file (immutable; eval, sample and pdf are const and
/// thread-safe).
class Material {
 public:
  /// Read the file at `path`.
  explicit Material(const std::string& path) {
    read(path, nullptr, 0);
    build_sampler();
  }
  /// Read an .fbrdf image already in memory (`name` labels the errors, as a path would).
  Material(const std::string& name, const void* bytes, size_t size) {
    read(name, static_cast<const char*>(bytes), size);
    build_sampler();
  }

  // --- what the file holds
  int bands() const { return int(lambda_.size()); }
  const std::vector<float>& wavelengths() const { return lambda_; }  ///< nm (RGB: 610, 550, 465)
  Kind kind() const { return kind_; }
  int lobes() const { return int(lobes_.size()); }
  bool two_sided() const { return two_sided_; }
  uint32_t version() const { return version_; }
  bool half_precision() const { return half_; }
  const std::string& source() const { return source_; }    ///< what was fitted
  const std::string& summary() const { return summary_; }  ///< the fit summary (JSON text; may be empty)
  float diffuse_weight() const { return w_diffuse_; }      ///< the sampler's cosine-lobe weight

  // --- evaluation (fr without the cosine; 0 below the horizon unless two-sided)
  /// Every band's value (out: bands() floats; RGB files: R, G, B).
  void eval_bands(const Vec3& wi, const Vec3& wo, float* out) const {
    Lookup l;
    if (!lookup(wi, wo, l)) {
      std::fill(out, out + bands(), 0.f);
      return;
    }
    for (int b = 0; b < bands(); ++b) out[b] = band(b, l);
  }
  /// At n wavelengths (nm): spectral files interpolate linearly between bands (end values beyond),
  /// RGB files upsample R, G, B with facet's RGB basis.
  void eval(const Vec3& wi, const Vec3& wo, const float* lambda, float* out, size_t n) const {
    Lookup l;
    if (!lookup(wi, wo, l)) {
      std::fill(out, out + n, 0.f);
      return;
    }
    if (kind_ == Kind::Rgb) {
      const float c[3] = {band(0, l), band(1, l), band(2, l)};
      for (size_t k = 0; k < n; ++k) {
        float w[3];
        detail::rgb_basis(lambda[k], w);
        out[k] = w[0] * c[0] + w[1] * c[1] + w[2] * c[2];
      }
      return;
    }
    int last0 = -1, last1 = -1;  // the last two bands evaluated (the wavelengths often share them)
    float v0 = 0, v1 = 0;
    for (size_t k = 0; k < n; ++k) {
      int i0 = 0, i1 = 0;
      float t = 0;
      band_lerp(lambda[k], i0, i1, t);
      if (i0 != last0) v0 = i0 == last1 ? v1 : band(i0, l);
      last0 = i0;
      v1 = i1 == i0 ? v0 : band(i1, l);
      last1 = i1;
      out[k] = (1 - t) * v0 + t * v1;
    }
  }
  float eval(const Vec3& wi, const Vec3& wo, float lambda) const {
    float v;
    eval(wi, wo, &lambda, &v, 1);
    return v;
  }

  // --- importance sampling (independent of wavelength)
  /// wo for wi and two uniform numbers in [0, 1): half vectors from the lobes' band-averaged
  /// retro-reflection Σ ρs·D·F(0)·G², mixed with cosine sampling (weight diffuse_weight()).
  Sample sample(const Vec3& wi_in, float u1, float u2) const {
    using namespace detail;
    Vec3 wi = wi_in, wo;
    const bool flip = two_sided_ && wi.z < 0;
    if (flip) wi.z = -wi.z;
    if (!(wi.z > 0)) return {};
    if (u1 < w_diffuse_) {
      wo = cosine_hemisphere(std::min(u1 / w_diffuse_, 0.99999994f), u2);
    } else {
      const float x = std::min((u1 - w_diffuse_) / (1 - w_diffuse_), 0.99999994f);
      size_t k = std::min(size_t(cell_index_(x)), cdf_.size() - 1);  // the first cell whose CDF exceeds x
      while (k > 0 && cell_pdf_[k] == 0) --k;
      const float lo = k ? cdf_[k - 1] : 0.f;
      const float r = cell_pdf_[k] > 0 ? std::clamp((x - lo) / cell_pdf_[k], 0.f, 1.f) : 0.5f;
      const int i = int(k / size_t(np_)), j = int(k % size_t(np_));
      // sin²θ uniform across the row, φ uniform across the column.
      const float sa = sin2_[i], sb = sin2_[i + 1];
      const float s2 = std::clamp(sa + r * (sb - sa), sa, sb);
      const float st = std::sqrt(s2), ct = std::sqrt(std::max(0.f, 1.f - s2));
      float sd, cd;
      sincos_quarter(u2 * (2 * kPi / float(np_)), sd, cd);
      const float cp = col_cos_[j] * cd - col_sin_[j] * sd, sp = col_sin_[j] * cd + col_cos_[j] * sd;
      Vec3 h{st * cp, st * sp, ct};
      const float ws = sampling_narrowing(wi);
      if (ws != 1.f) h = normalize(Vec3{h.x, h.y, h.z / ws});  // h' → h: tan θh = W tan θh'
      if (!(dot(wi, h) > 0)) return {};
      wo = normalize(reflect(wi, h));
    }
    if (!(wo.z > 0)) return {};
    const float p = pdf(wi, wo);
    if (!(p > 0)) return {};
    if (flip) wo.z = -wo.z;
    return {wo, p};
  }
  /// The solid-angle density sample() draws wo with.
  float pdf(const Vec3& wi_in, const Vec3& wo_in) const {
    using namespace detail;
    Vec3 wi = wi_in, wo = wo_in;
    if (!upper(wi, wo)) return 0.f;
    float p = w_diffuse_ * (wo.z > 0 ? wo.z * kInvPi : 0.f);
    if (w_diffuse_ < 1.f) {
      const Vec3 h = normalize(add(wi, wo));
      const float c = dot(wi, h);
      if (c > 0) {
        const float ws = sampling_narrowing(wi);
        float ph;
        if (ws == 1.f) {
          ph = pdf_h(h);
        } else {  // the table's density at h' times dω'/dω = cos³θh' / (W² cos³θh)
          const Vec3 hp = normalize(Vec3{h.x, h.y, h.z * ws});
          const float r = hp.z / (ws * h.z);
          ph = pdf_h(hp) * r * r * r * ws;
        }
        p += (1 - w_diffuse_) * ph / (4 * c);
      }
    }
    return p;
  }
  /// The narrowing factor W(θd) at each θd node (empty: none; version 5 files).
  const std::vector<float>& narrowing() const { return narrowing_; }

 private:
  using Axis = detail::Axis;
  using Lerp = detail::Lerp;
  struct Lobe {
    std::vector<float> rho_s, D, F, G;  // per band: ρs; D [θh][φh], F [θd][φd], G [θ][φ] tables
  };
  static constexpr int kMaxResidualRank = 64;        // facet's compress::kMaxResidualRank
  static constexpr float kMaxLogResidual = 8.f;      // and compress::kMaxLogResidual
  struct Lookup {
    Lerp th, ph, td, fpd, gi, go, gpi, gpo;
    float inv_cc = 0;
    float rr[kMaxResidualRank];  // the residual's basis rows at the pair (version 7)
  };

  // Grid: θh, φh, θd, φd, G elevation, G azimuth, F azimuth.
  Axis th_, ph_, td_, pd_, g_, gp_{1, 0.f, 3.14159265358979f, false, false, true}, fp_{gp_};
  size_t nd_ = 0, nf_ = 0, ng_ = 0;  // entries of D, F, G per band
  std::vector<float> lambda_, rho_d_, clamp_;
  std::vector<float> narrowing_;  // W per θd node (version 5), empty: none
  std::vector<float> q_;          // the diffuse shape, [band][G elevation node] (version 6), empty: none
  std::vector<Lobe> lobes_;
  // The residual (version 7): its axes θh', φh, θd, φd, rank, basis rows [rank][entries] and
  // coefficients [band][rank]; rank 0: none.
  Axis rth_, rph_, rtd_, rpd_;
  int rrank_ = 0;
  std::vector<float> rbasis_, rcoeffs_;
  Kind kind_ = Kind::Spectral;
  bool two_sided_ = false, half_ = false;
  uint32_t version_ = 0;
  std::string source_, summary_;
  // Sampler: nt_ × np_ cells over θh ∈ [0, π/2] (sin² of their edges: sin2_) × φh ∈ [0, 2π).
  int nt_ = 0, np_ = 0;
  std::vector<float> cell_pdf_, cdf_, sin2_, row_scale_, col_cos_, col_sin_;
  float w_diffuse_ = 1.f;
  detail::Index band_index_, row_index_, cell_index_;  // over the wavelengths, sin2_, (0, cdf_...)

  bool upper(Vec3& wi, Vec3& wo) const {
    if (two_sided_ && wi.z < 0) {
      wi.z = -wi.z;
      wo.z = -wo.z;
    }
    return wi.z > 0 && wo.z > 0;
  }
  static Vec3 raise(const Vec3& w) {  // below the fit's domain: raised to its edge, same azimuth
    using detail::kGrazingCos;
    if (w.z >= kGrazingCos) return w;
    float r = std::sqrt(w.x * w.x + w.y * w.y), s = std::sqrt(1 - kGrazingCos * kGrazingCos);
    return r > 0 ? Vec3{w.x * s / r, w.y * s / r, kGrazingCos} : Vec3{s, 0.f, kGrazingCos};
  }
  // The interpolation positions of a direction pair, shared by every band and lobe.
  bool lookup(Vec3 wi, Vec3 wo, Lookup& l) const {
    using namespace detail;
    if (!upper(wi, wo)) return false;
    wi = raise(wi);
    wo = raise(wo);
    Vec3 h = normalize(add(wi, wo));
    if (h.x == 0 && h.y == 0 && h.z == 0) h = {0, 0, 1};
    const Vec3 dh = sub(wi, h);
    const float theta_d = 2.f * asin01_poly(0.5f * std::sqrt(dot(dh, dh)));
    l.td = td_.lerp(theta_d);
    float theta_hp;
    if (narrowing_.empty()) {
      theta_hp = theta_of(h);
    } else {  // D's coordinate: tan θh' = tan θh / W(θd)
      const float w = (1 - l.td.t) * narrowing_[l.td.i0] + l.td.t * narrowing_[l.td.i1];
      theta_hp = atan2_poly(std::sqrt(h.x * h.x + h.y * h.y), h.z * w);
    }
    l.th = th_.lerp(theta_hp);
    const float phi_h = atan2_poly(h.y, h.x);
    l.ph = ph_.lerp(phi_h);
    float phi_d = 0;
    if (fp_.n > 1 || rrank_ > 0) {  // φd: wi's azimuth in the half vector's frame
      const float st = std::sqrt(h.x * h.x + h.y * h.y);
      const float cp = st > 1e-7f ? h.x / st : 1.f, sp = st > 1e-7f ? h.y / st : 0.f;
      const float x1 = cp * wi.x + sp * wi.y, y1 = cp * wi.y - sp * wi.x;
      phi_d = atan2_poly(y1, h.z * x1 - st * wi.z);
      if (fp_.n > 1) l.fpd = fp_.lerp(phi_d);
    }
    if (rrank_ > 0) residual_rows(theta_hp, phi_h, theta_d, phi_d, l.rr);
    l.gi = g_.lerp(theta_of(wi));
    l.go = g_.lerp(theta_of(wo));
    if (gp_.n > 1) {
      l.gpi = gp_.lerp(atan2_poly(wi.y, wi.x));
      l.gpo = gp_.lerp(atan2_poly(wo.y, wo.x));
    }
    l.inv_cc = 1.f / (std::max(wi.z, 1e-6f) * std::max(wo.z, 1e-6f));
    return true;
  }
  float lobe_term(const Lobe& k, int b, const Lookup& l) const {
    using detail::lerp1;
    using detail::lerp2;
    const float* G = k.G.data() + size_t(b) * ng_;
    const float* F = k.F.data() + size_t(b) * nf_;
    const float gg = gp_.n == 1 ? lerp1(G, l.gi) * lerp1(G, l.go) : lerp2(G, gp_.n, l.gi, l.gpi) * lerp2(G, gp_.n, l.go, l.gpo);
    const float f = fp_.n == 1 ? lerp1(F, l.td) : lerp2(F, fp_.n, l.td, l.fpd);
    return k.rho_s[b] * lerp2(k.D.data() + size_t(b) * nd_, ph_.n, l.th, l.ph) * f * gg * l.inv_cc;
  }
  // The residual's basis rows at the angles: each row's quadrilinear interpolant over the 16
  // corners (flat index ((iθh·nφh + iφh)·nθd + iθd)·nφd + iφd).
  void residual_rows(float theta_hp, float phi_h, float theta_d, float phi_d, float* rows) const {
    const Lerp a = rth_.lerp(theta_hp), b = rph_.lerp(phi_h), c = rtd_.lerp(theta_d), d = rpd_.lerp(phi_d);
    const uint32_t nb = uint32_t(rph_.n), nc = uint32_t(rtd_.n), nd = uint32_t(rpd_.n);
    uint32_t idx[16];
    float w[16];
    int k = 0;
    for (int ia = 0; ia < 2; ++ia)
      for (int ib = 0; ib < 2; ++ib)
        for (int ic = 0; ic < 2; ++ic)
          for (int id = 0; id < 2; ++id, ++k) {
            idx[k] = ((uint32_t(ia ? a.i1 : a.i0) * nb + uint32_t(ib ? b.i1 : b.i0)) * nc + uint32_t(ic ? c.i1 : c.i0)) * nd +
                     uint32_t(id ? d.i1 : d.i0);
            w[k] = (ia ? a.t : 1 - a.t) * (ib ? b.t : 1 - b.t) * (ic ? c.t : 1 - c.t) * (id ? d.t : 1 - d.t);
          }
    const size_t ne = size_t(rth_.n) * size_t(rph_.n) * size_t(rtd_.n) * size_t(rpd_.n);
    for (int j = 0; j < rrank_; ++j) {
      const float* row = rbasis_.data() + size_t(j) * ne;
      float s = 0;
      for (int q = 0; q < 16; ++q) s += w[q] * row[idx[q]];
      rows[j] = s;
    }
  }
  float band(int b, const Lookup& l) const {  // (ρd·Q·Q + Σ lobes)·exp(r), clamped
    const float* Q = q_.data() + size_t(b) * size_t(g_.n);
    const float diffuse = q_.empty() ? rho_d_[b] : rho_d_[b] * detail::lerp1(Q, l.gi) * detail::lerp1(Q, l.go);
    float v = diffuse + lobe_term(lobes_[0], b, l);
    for (size_t k = 1; k < lobes_.size(); ++k) v += lobe_term(lobes_[k], b, l);
    if (rrank_ > 0) {
      const float* c = rcoeffs_.data() + size_t(b) * size_t(rrank_);
      float s = 0;
      for (int j = 0; j < rrank_; ++j) s += c[j] * l.rr[j];
      s = s < -kMaxLogResidual ? -kMaxLogResidual : s > kMaxLogResidual ? kMaxLogResidual : s;
      v *= std::exp(s);
    }
    return std::min(v, clamp_[b]);
  }
  void band_lerp(float lambda, int& i0, int& i1, float& t) const {
    const int n = bands();
    if (n <= 1 || !(lambda > lambda_[0])) return;
    if (lambda >= lambda_[n - 1]) {
      i0 = i1 = n - 1;
      return;
    }
    i0 = band_index_(lambda);
    i1 = i0 + 1;
    t = std::clamp((lambda - lambda_[i0]) / (lambda_[i1] - lambda_[i0]), 0.f, 1.f);
  }
  static Vec3 cosine_hemisphere(float u1, float u2) {  // Shirley–Chiu concentric disk, lifted
    float ox = 2.f * u1 - 1.f, oy = 2.f * u2 - 1.f;
    bool xw = std::abs(ox) > std::abs(oy);
    float r = xw ? ox : oy, num = xw ? oy : ox;
    float a = r != 0.f ? 0.25f * detail::kPi * (num / r) : 0.f, s, c;
    detail::sincos_quarter(a, s, c);
    float dx = xw ? r * c : r * s, dy = xw ? r * s : r * c;
    return {dx, dy, std::sqrt(std::max(0.f, 1.f - dx * dx - dy * dy))};
  }
  float eval_d(const std::vector<float>& D, float theta, float phi) const {
    return detail::lerp2(D.data(), ph_.n, th_.lerp(theta), ph_.lerp(phi));
  }
  // ∫ D cos θh dh over the hemisphere: exact along φh, midpoint rule along θh.
  // Q(0)·2∫ Q(θ) cos θ sin θ dθ of band b (1 without a diffuse shape): the shape's factor in the
  // diffuse term's normal-incidence albedo, by the midpoint rule on 256 steps.
  double diffuse_shape_albedo(size_t b) const {
    if (q_.empty()) return 1.0;
    const float* Q = q_.data() + b * size_t(g_.n);
    constexpr int n = 256;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double th = (i + 0.5) * (detail::kPiD / 2) / n;
      sum += detail::lerp1(Q, g_.lerp(float(th))) * std::cos(th) * std::sin(th);
    }
    return detail::lerp1(Q, g_.lerp(0.f)) * 2 * sum * (detail::kPiD / 2) / n;
  }
  double d_cos_integral(const float* D) const {
    const double full = 2.0 * detail::kPiD / (double(ph_.hi) - ph_.lo);
    double sum = 0;
    for (int i = 0; i < th_.n; ++i) {
      double a, b;
      th_.cell_edges(i, a, b);
      const double band = 0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a));
      for (int j = 0; j < ph_.n; ++j) {
        double pa, pb;
        ph_.cell_edges(j, pa, pb);
        sum += double(D[size_t(i) * ph_.n + j]) * band * (pb - pa) * full;
      }
    }
    return sum;
  }
  int phi_cell(const Vec3& h) const {
    using detail::kPi;
    float phi = detail::atan2_poly(h.y, h.x);
    if (!(phi == phi)) return 0;
    phi += float(phi < 0) * (2 * kPi);
    int j = std::clamp(int(phi * (float(np_) / (2 * kPi))), 0, np_ - 1);
    auto side = [&](int e) { return col_cos_[e] * h.y - col_sin_[e] * h.x; };  // < 0: h before edge e
    if (j > 0 && side(j) < 0) --j;
    else if (j + 1 < np_ && side(j + 1) >= 0) ++j;
    return j;
  }
  // The W the sampler scales half vectors by: W(θd = θi), the mirror configuration's.
  float sampling_narrowing(const Vec3& wi) const {
    if (narrowing_.empty()) return 1.f;
    const Lerp l = td_.lerp(std::acos(std::clamp(wi.z, 0.f, 1.f)));
    return (1 - l.t) * narrowing_[l.i0] + l.t * narrowing_[l.i1];
  }
  float pdf_h(const Vec3& h) const {
    if (!(h.z > 0) || w_diffuse_ >= 1.f) return 0.f;
    const int i = std::clamp(row_index_(h.x * h.x + h.y * h.y), 0, nt_ - 1);
    return cell_pdf_[size_t(i) * np_ + phi_cell(h)] * h.z * row_scale_[i];
  }

  void build_sampler();
  void read(const std::string& path, const char* bytes, size_t size);
  Axis read_axis(detail::Bytes& r, const char* name);
  void check_grid(const detail::Bytes& r) const;
  void check_residual_axes(const detail::Bytes& r) const;
  void read_lobe_tables(detail::Bytes& r, Lobe& lobe, uint32_t rank, uint32_t g_rank, uint32_t f_rank,
                        const std::string& what);
  void basis(detail::Bytes& r, std::vector<float>& out, size_t entries, uint32_t rank, const std::string& what);
  void coefficients(detail::Bytes& r, std::vector<float>& out, uint32_t rank, const std::string& what);
  void scalars(detail::Bytes& r, std::vector<float>& out, const std::string& what);
  void g_shape(float* G) const;
};

// The sampler's tables (facet's FactoredBrdf::build_sampler): a piecewise-constant density of
// half vectors over cells whose θ edges are the θh axis's cell edges and centres and whose φ
// columns split [0, 2π) into max(32, 4·nφh); each cell weighs the largest band-averaged
// retro-reflection of the lobes, Σ ρs·D·F(0)·G(θh, φh)², at its corners and centre times
// ∫ cos θ sin θ dθ dφ over it.
inline void Material::build_sampler() {
  const size_t nb = lambda_.size();
  if (kind_ == Kind::Spectral) band_index_ = detail::Index(lambda_);
  std::vector<double> retro_sum(nd_, 0.0);
  double a_d = 0, a_s = 0;
  auto add_lobe = [&](const Lobe& k, size_t b) {
    const float* D = k.D.data() + b * nd_;
    const float* G = k.G.data() + b * ng_;
    const float g0 = G[0], f0 = k.F[b * nf_];
    // the lobe's retro-reflection ρs·D·F(0)·G(θh, φh)² at every D node, summed in double
    for (int i = 0; i < th_.n; ++i)
      for (int j = 0; j < ph_.n; ++j) {
        const float gh = detail::lerp2(G, gp_.n, g_.lerp(float(th_.node(i))), gp_.lerp(float(ph_.node(j))));
        retro_sum[size_t(i) * ph_.n + j] += double(k.rho_s[b]) * D[size_t(i) * ph_.n + j] * f0 * gh * gh / double(nb);
      }
    a_s += 4.0 * k.rho_s[b] * d_cos_integral(D) * f0 * g0 * g0 / double(nb);
  };
  for (size_t b = 0; b < nb; ++b) {
    add_lobe(lobes_[0], b);
    a_d += detail::kPiD * rho_d_[b] * diffuse_shape_albedo(b) / double(nb);
  }
  for (size_t k = 1; k < lobes_.size(); ++k)
    for (size_t b = 0; b < nb; ++b) add_lobe(lobes_[k], b);
  const std::vector<float> retro(retro_sum.begin(), retro_sum.end());
  // θ edges: every θh cell halved, closed to [0, π/2].
  std::vector<double> edges;
  if (th_.lo > 0) edges.push_back(0.0);
  for (int i = 0; i < th_.n; ++i) {
    double a, b;
    th_.cell_edges(i, a, b);
    if (edges.empty() || edges.back() < a) edges.push_back(a);
    edges.push_back(th_.to_x((2 * i + 1) / (2.0 * th_.n)));
    edges.push_back(b);
  }
  if (edges.back() < detail::kPiD / 2 - 1e-9) edges.push_back(detail::kPiD / 2);
  edges.back() = std::min(edges.back(), detail::kPiD / 2);
  nt_ = int(edges.size()) - 1;
  np_ = std::max(32, 4 * ph_.n);
  const double dphi = 2 * detail::kPiD / np_;
  cell_pdf_.assign(size_t(nt_) * np_, 0.f);
  std::vector<double> w(cell_pdf_.size());
  double total = 0;
  for (int i = 0; i < nt_; ++i) {
    const double a = edges[i], b = edges[i + 1];
    const double band = 0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a));
    for (int j = 0; j < np_; ++j) {
      const double p0 = j * dphi, p1 = (j + 1) * dphi;
      float m = 0;
      for (double tt : {a, b, 0.5 * (a + b)})
        for (double pp : {p0, p1, 0.5 * (p0 + p1)}) m = std::max(m, eval_d(retro, float(tt), float(pp)));
      w[size_t(i) * np_ + j] = double(m) * band * dphi;
      total += w[size_t(i) * np_ + j];
    }
  }
  sin2_.resize(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) sin2_[i] = float(std::sin(edges[i]) * std::sin(edges[i]));
  sin2_.front() = std::max(0.f, sin2_.front());
  row_index_ = detail::Index(sin2_);
  row_scale_.assign(size_t(nt_), 0.f);
  for (int i = 0; i < nt_; ++i) {
    const double band = 0.5 * (double(sin2_[i + 1]) - double(sin2_[i]));
    row_scale_[i] = band > 0 ? float(1.0 / (band * dphi)) : 0.f;
  }
  col_cos_.resize(size_t(np_) + 1);
  col_sin_.resize(size_t(np_) + 1);
  for (int j = 0; j <= np_; ++j) {
    col_cos_[j] = float(std::cos(j * dphi));
    col_sin_[j] = float(std::sin(j * dphi));
  }
  cdf_.assign(cell_pdf_.size(), 1.f);
  if (!(total > 0) || !std::isfinite(total)) {
    w_diffuse_ = 1.f;  // no specular term: cosine sampling alone
    return;
  }
  double acc = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    cell_pdf_[k] = float(w[k] / total);
    acc += w[k] / total;
    cdf_[k] = float(acc);
  }
  cdf_.back() = 1.f;
  std::vector<float> with_zero(cdf_.size() + 1, 0.f);  // interval k of (0, cdf...) is cell k
  std::copy(cdf_.begin(), cdf_.end(), with_zero.begin() + 1);
  cell_index_ = detail::Index(std::move(with_zero));
  // The mix: A_d = π·mean ρd against A_s = Σ 4·mean ρs·∫D cos·F(0)·G(0)², clamped to [0.05, 0.95].
  const double wd = a_d + a_s > 0 ? a_d / (a_d + a_s) : 0.5;
  w_diffuse_ = float(std::clamp(wd, 0.05, 0.95));
}

inline Material::Axis Material::read_axis(detail::Bytes& r, const char* name) {
  const std::string f = std::string("axis ") + name;
  Axis a;
  const uint32_t n = r.get<uint32_t>(f);
  if (n < 1 || n > 4096) r.fail(f, " has ", n, " nodes (expected 1..4096)");
  a.n = int(n);
  const uint8_t sp = r.get<uint8_t>(f), nd = r.get<uint8_t>(f), per = r.get<uint8_t>(f);
  r.get<uint8_t>(f);
  if (sp > 1) r.fail(f, " spacing ", int(sp), " (expected 0 uniform or 1 sqrt)");
  if (nd > 1) r.fail(f, " node placement ", int(nd), " (expected 0 or 1)");
  if (per > 1) r.fail(f, " periodic flag ", int(per), " (expected 0 or 1)");
  a.sqrt = sp == 1;
  a.endpoints = nd == 1;
  a.periodic = per == 1;
  a.lo = r.finite(f + " lo");
  a.hi = r.finite(f + " hi");
  return a;
}

// The residual's axes (facet's FactoredModel::validate): inside [0, π] (φh: [0, 2π]), φh and φd
// periodic (uniform, cell-centred), θh and θd not.
inline void Material::check_residual_axes(const detail::Bytes& r) const {
  using detail::kPi;
  auto check = [&](const Axis& a, const char* name, bool circle, bool periodic) {
    const float top = circle ? 2 * kPi : kPi;
    if (!(a.lo >= 0.f) || !(a.hi <= top + 1e-5f) || !(a.hi > a.lo))
      r.fail("residual axis ", name, " range [", a.lo, ", ", a.hi, "] (expected 0 <= lo < hi <= ", circle ? "2 pi)" : "pi)");
    if (a.periodic != periodic) r.fail("residual axis ", name, periodic ? " must be periodic" : " must not be periodic");
    if (a.periodic && (a.sqrt || a.endpoints)) r.fail("residual axis ", name, " is periodic but not uniform cell-centred");
  };
  check(rth_, "theta_h", false, false);
  check(rph_, "phi_h", true, true);
  check(rtd_, "theta_d", false, false);
  check(rpd_, "phi_d", false, true);
}

// The grid's rules (facet's validate_grid).
inline void Material::check_grid(const detail::Bytes& r) const {
  using detail::kPi;
  auto check = [&](const Axis& a, const char* name, bool circle) {
    const float top = circle ? 2 * kPi : kPi;
    if (!(a.lo >= 0.f) || !(a.hi <= top + 1e-5f) || !(a.hi > a.lo))
      r.fail("grid axis ", name, " range [", a.lo, ", ", a.hi, "] (expected 0 <= lo < hi <= ", circle ? "2 pi)" : "pi)");
    if (a.periodic && (a.sqrt || a.endpoints)) r.fail("grid axis ", name, " is periodic but not uniform cell-centred");
  };
  check(th_, "theta_h", false);
  check(ph_, "phi_h", true);
  check(td_, "theta_d", false);
  check(pd_, "phi_d", false);
  check(g_, "G", false);
  if (!g_.endpoints || g_.n < 2) r.fail("G axis needs >= 2 end-point nodes");
  if (!ph_.periodic) r.fail("grid axis phi_h must be periodic");
  const double periods = 2 * detail::kPiD / (double(ph_.hi) - ph_.lo);
  if (!(periods <= 8192) || std::abs(periods - std::round(periods)) > 1e-4 * periods)
    r.fail("grid axis phi_h has period ", ph_.hi - ph_.lo, ", which is not 2 pi / k for a whole k <= 8192");
  check(fp_, "F phi", false);
  if (fp_.n > 1 && (!fp_.periodic || fp_.lo != 0.f || std::abs(fp_.hi - kPi) > 1e-5f || fp_.n != pd_.n ||
                    pd_.lo != 0.f || std::abs(pd_.hi - kPi) > 1e-5f || pd_.sqrt || pd_.endpoints ||
                    size_t(td_.n) * size_t(fp_.n) > 65535))
    r.fail("F's azimuth axis must be periodic over [0, pi) on the phi_d axis's nodes, F at most 65535 entries");
  check(gp_, "G phi", true);
  if (!gp_.periodic || gp_.lo != 0.f || (std::abs(gp_.hi - kPi) > 1e-5f && std::abs(gp_.hi - 2 * kPi) > 1e-5f) ||
      gp_.n > 128)
    r.fail("G's azimuth axis must be periodic over [0, pi) or [0, 2 pi) with 1..128 nodes");
}

// A spectral basis: `rank` rows of `entries` values, then the coefficients (version 8: one vec
// over the bands per row; before: bands × rank f32); each band's table is Σ_i c[b][i]·row_i (in
// float, in row order), negatives set to 0.
inline void Material::basis(detail::Bytes& r, std::vector<float>& out, size_t entries, uint32_t rank,
                            const std::string& what) {
  const size_t nb = lambda_.size();
  std::vector<float> rows(entries * rank), coeffs;
  for (uint32_t i = 0; i < rank; ++i) {
    std::ostringstream f;
    f << what << "basis row " << i;
    r.vec(rows.data() + i * entries, entries, half_, f.str());
  }
  coefficients(r, coeffs, rank, what);
  out.assign(nb * entries, 0.f);
  for (size_t b = 0; b < nb; ++b) {
    float* d = out.data() + b * entries;
    for (uint32_t i = 0; i < rank; ++i) {
      const float c = coeffs[b * rank + i];
      const float* row = rows.data() + i * entries;
      for (size_t e = 0; e < entries; ++e) d[e] += c * row[e];
    }
    for (size_t e = 0; e < entries; ++e) d[e] = std::max(d[e], 0.f);
  }
}

// A basis's coefficients, [band][row]: version 8 one vec over the bands per row, before
// bands × rank f32.
inline void Material::coefficients(detail::Bytes& r, std::vector<float>& out, uint32_t rank, const std::string& what) {
  const size_t nb = lambda_.size();
  out.resize(nb * rank);
  if (version_ < 8) {
    for (auto& c : out) c = r.finite(what + "basis coefficients");
    return;
  }
  std::vector<float> column(nb);
  for (uint32_t i = 0; i < rank; ++i) {
    r.vec(column.data(), nb, half_, what + "basis coefficients of row " + std::to_string(i));
    for (size_t b = 0; b < nb; ++b) out[b * rank + i] = column[b];
  }
}

// A per-band scalar (ρd, ρs): version 8 one vec over the bands, before bands × f32.
inline void Material::scalars(detail::Bytes& r, std::vector<float>& out, const std::string& what) {
  out.resize(lambda_.size());
  if (version_ >= 8) r.vec(out.data(), out.size(), half_, what);
  else
    for (auto& v : out) v = r.finite(what);
}

// The shape facet's fit keeps G in, applied to a G rebuilt from a basis (project_g_shape): the
// pole row one value (its mean, in double), each azimuth column non-increasing in θ and falling
// no faster than cos² per node (c = cos θ_k / cos θ_{k−1}), the horizon row 0.
inline void Material::g_shape(float* G) const {
  const int ng = g_.n, np = gp_.n;
  double pole = 0;
  for (int m = 0; m < np; ++m) pole += double(G[m]);
  for (int m = 0; m < np; ++m) G[m] = float(std::max(0.0, pole / np));
  for (int k = 1; k < ng - 1; ++k) {
    const double c = std::max(0.0, std::cos(g_.node(k))) / std::max(1e-12, std::cos(g_.node(k - 1)));
    for (int m = 0; m < np; ++m) {
      const size_t i = size_t(k) * np + m;
      G[i] = std::clamp(G[i], float(G[i - np] * c * c), G[i - np]);
    }
  }
  for (int m = 0; m < np; ++m) G[size_t(ng - 1) * np + m] = 0.f;
}

// D (per band, or rebuilt from its basis), then F's basis (version 8) and G's when there are.
inline void Material::read_lobe_tables(detail::Bytes& r, Lobe& lobe, uint32_t rank, uint32_t g_rank, uint32_t f_rank,
                                       const std::string& what) {
  const size_t nb = lambda_.size();
  if (rank == 0) {
    lobe.D.resize(nb * nd_);
    for (size_t b = 0; b < nb; ++b) r.vec(lobe.D.data() + b * nd_, nd_, half_, what + "band " + std::to_string(b) + " D");
  } else {
    basis(r, lobe.D, nd_, rank, what);
  }
  if (f_rank) basis(r, lobe.F, nf_, f_rank, what + "F ");
  if (g_rank) {
    basis(r, lobe.G, ng_, g_rank, what + "G ");
    for (size_t b = 0; b < nb; ++b) g_shape(lobe.G.data() + b * ng_);
  }
}

inline void Material::read(const std::string& path, const char* bytes, size_t size_in) {
  detail::Bytes r;
  r.path = path;
  if (bytes) {
    r.data.assign(bytes, bytes + size_in);
  } else {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) r.fail("cannot open file");
    const std::streamoff size = in.tellg();
    if (size < 0) r.fail("cannot read file");
    if (uint64_t(size) > (uint64_t(1) << 32)) r.fail("file is ", size, " bytes (an .fbrdf is at most 4 GiB)");
    r.data.resize(size_t(size));
    in.seekg(0);
    in.read(r.data.data(), size);
    if (in.gcount() != size) r.fail("short read");
  }
  r.need(8, "magic");
  if (std::memcmp(r.data.data(), "FBRDF\0\0\0", 8) != 0) r.fail("bad magic (expected \"FBRDF\\0\\0\\0\")");
  r.pos = 8;
  version_ = r.get<uint32_t>("version");
  if (version_ < 1 || version_ > 8) r.fail("version ", version_, " (this reader knows versions 1 to 8)");
  const uint32_t nb = r.get<uint32_t>("band count");
  if (nb < 1 || nb > 100000) r.fail("band count ", nb, " (expected 1..100000)");
  const uint8_t kind = r.get<uint8_t>("band kind"), two = r.get<uint8_t>("two-sided flag");
  const uint8_t prec = r.get<uint8_t>("precision"), reserved = r.get<uint8_t>("reserved byte");
  if (kind > 1) r.fail("band kind ", int(kind), " (expected 0 spectral or 1 RGB)");
  if (two > 1) r.fail("two-sided flag ", int(two), " (expected 0 or 1)");
  if (prec > 1) r.fail("precision ", int(prec), " (expected 0 f32 or 1 f16)");
  if (reserved != 0) r.fail("reserved byte is ", int(reserved), " (expected 0)");
  if (kind == 1 && nb != 3) r.fail("RGB file with ", nb, " bands (expected 3)");
  kind_ = kind == 1 ? Kind::Rgb : Kind::Spectral;
  two_sided_ = two == 1;
  half_ = prec == 1;
  uint32_t rank = 0, g_rank = 0, nlobes = 1;
  if (version_ <= 3) {
    rank = r.get<uint32_t>("basis rank");
    if (rank > nb) r.fail("basis rank ", rank, " exceeds the band count ", nb);
    g_rank = version_ >= 3 ? r.get<uint32_t>("G basis rank") : 0;
    if (g_rank > nb) r.fail("G basis rank ", g_rank, " exceeds the band count ", nb);
  } else {
    nlobes = r.get<uint32_t>("lobe count");
    if (nlobes < 1 || nlobes > 16) r.fail("lobe count ", nlobes, " (expected 1..16)");
  }
  th_ = read_axis(r, "theta_h");
  ph_ = read_axis(r, "phi_h");
  td_ = read_axis(r, "theta_d");
  pd_ = read_axis(r, "phi_d");
  g_ = read_axis(r, "G");
  if (version_ >= 3) gp_ = read_axis(r, "G azimuth");
  if (version_ >= 4) fp_ = read_axis(r, "F azimuth");
  if (version_ >= 5) {
    const uint32_t nw = r.get<uint32_t>("narrowing entries");
    if (nw != uint32_t(td_.n) && !(version_ >= 6 && nw == 0))
      r.fail("the narrowing table has ", nw, " entries, expected one per theta_d node (", td_.n, ")");
    narrowing_.resize(nw);
    for (auto& x : narrowing_) {
      x = r.finite("narrowing factor");
      if (!(x >= 0.02f && x <= 1.f)) r.fail("a narrowing factor is ", x, " (expected 0.02 to 1)");
    }
  }
  check_grid(r);
  auto text = [&](const char* field) {
    const uint32_t n = r.get<uint32_t>(field);
    if (n > (1u << 24)) r.fail("field ", field, " length ", n, " exceeds ", 1u << 24);
    r.need(n, field);
    std::string s(r.data.data() + r.pos, n);
    r.pos += n;
    return s;
  };
  source_ = text("source description");
  summary_ = text("fit summary");
  nd_ = size_t(th_.n) * size_t(ph_.n);
  nf_ = size_t(td_.n) * size_t(fp_.n);
  ng_ = size_t(g_.n) * size_t(gp_.n);
  // Everything after this point has a size fixed by the header (version 4: and each lobe's two
  // ranks): check it against the file before allocating anything.
  const bool v8 = version_ >= 8;
  auto basis_bytes = [&](uint64_t rank, uint64_t entries) {
    return rank * detail::vec_bytes(entries, half_) + (v8 ? rank * detail::vec_bytes(nb, half_) : 4ull * nb * rank);
  };
  auto lobe_bytes = [&](uint64_t rk, uint64_t gk, uint64_t fk) {
    uint64_t n = v8 ? detail::vec_bytes(nb, half_) : 4ull * nb;  // ρs
    n += fk ? basis_bytes(fk, nf_) : nb * detail::vec_bytes(nf_, half_);
    n += gk ? basis_bytes(gk, ng_) : nb * detail::vec_bytes(ng_, half_);
    n += rk ? basis_bytes(rk, nd_) : nb * detail::vec_bytes(nd_, half_);
    return n;
  };
  auto peek = [&](uint64_t at) {
    uint32_t x;
    std::memcpy(&x, r.data.data() + r.pos + at, 4);
    return x;
  };
  const uint64_t left = r.data.size() - r.pos;
  uint64_t rest;
  uint32_t q_rank = 0;
  if (version_ <= 3) {
    rest = 4ull * nb + (version_ >= 2 ? 8ull : 4ull) * nb + lobe_bytes(rank, g_rank, 0) + 8;
  } else {
    rest = 8ull * nb + (v8 ? detail::vec_bytes(nb, half_) : 4ull * nb);  // wavelengths, clamp; ρd
    if (version_ >= 6) {  // the diffuse shape: its node count (version 8: and basis rank), then Q
      const uint64_t fields = v8 ? 8 : 4;
      if (left < rest + fields) r.fail("file is ", r.data.size(), " bytes but its header implies at least ", r.pos + rest + fields,
                                       " (truncated or corrupt; the diffuse shape's node count)");
      const uint32_t nq = peek(rest);
      q_rank = v8 ? peek(rest + 4) : 0;
      if (nq != uint32_t(g_.n) && !(version_ >= 7 && nq == 0))
        r.fail("the diffuse shape has ", nq, " nodes, expected one per G elevation node (", g_.n, version_ >= 7 ? ", or 0 for none)" : ")");
      if (q_rank > nb || (q_rank && !nq)) r.fail("the diffuse shape's basis rank is ", q_rank, " (expected 0..", nq ? nb : 0, ")");
      rest += fields + (q_rank ? basis_bytes(q_rank, nq) : nq ? uint64_t(nb) * detail::vec_bytes(nq, half_) : 0);
    }
    for (uint32_t k = 0; k < nlobes && rest <= left; ++k) {
      const uint64_t fields = v8 ? 12 : 8;
      if (left < rest + fields) r.fail("file is ", r.data.size(), " bytes but its header implies at least ", r.pos + rest + fields,
                                       " (truncated or corrupt; lobe ", k, "'s basis ranks)");
      const uint32_t rk = peek(rest), gk = peek(rest + 4), fk = v8 ? peek(rest + 8) : 0;
      if (rk > nb) r.fail("lobe ", k, " D basis rank ", rk, " exceeds the band count ", nb);
      if (gk > nb) r.fail("lobe ", k, " G basis rank ", gk, " exceeds the band count ", nb);
      if (fk > nb) r.fail("lobe ", k, " F basis rank ", fk, " exceeds the band count ", nb);
      rest += fields + lobe_bytes(rk, gk, fk);
    }
    if (version_ >= 7 && rest <= left) {  // the residual: rank and axes read here, to size its tables
      if (left < rest + 4) r.fail("file is ", r.data.size(), " bytes but its header implies at least ", r.pos + rest + 4,
                                  " (truncated or corrupt; the residual's rank)");
      const uint32_t rank = peek(rest);
      if ((rank < 1 && !v8) || rank > uint32_t(kMaxResidualRank))
        r.fail("residual rank ", rank, " (expected ", v8 ? 0 : 1, "..", kMaxResidualRank, ")");
      rest += 4;
      if (rank > 0) {
        if (left < rest + 64) r.fail("file is ", r.data.size(), " bytes but its header implies at least ", r.pos + rest + 64,
                                     " (truncated or corrupt; the residual's axes)");
        detail::Bytes rr{r.path, {}, 0};
        const size_t at = r.pos + size_t(rest);
        rr.data.assign(r.data.begin() + long(at), r.data.begin() + long(at + 64));
        rth_ = read_axis(rr, "residual theta_h");
        rph_ = read_axis(rr, "residual phi_h");
        rtd_ = read_axis(rr, "residual theta_d");
        rpd_ = read_axis(rr, "residual phi_d");
        check_residual_axes(r);
        const uint64_t ne = uint64_t(rth_.n) * uint64_t(rph_.n) * uint64_t(rtd_.n) * uint64_t(rpd_.n);
        if (ne > (uint64_t(1) << 26)) r.fail("residual grid of ", ne, " nodes (at most ", uint64_t(1) << 26, ")");
        rrank_ = int(rank);
        rest += 64 + basis_bytes(rank, ne);
      }
    }
    rest += 8;
  }
  if (left != rest) r.fail("file is ", r.data.size(), " bytes but its header implies ", r.pos + rest, " (truncated or corrupt)");
  uint64_t stored;
  std::memcpy(&stored, r.data.data() + r.data.size() - 8, 8);
  if (stored != detail::fnv1a64(r.data.data(), r.data.size() - 8)) r.fail("checksum mismatch (the file is corrupt)");

  lambda_.resize(nb);
  rho_d_.resize(nb);
  clamp_.assign(nb, std::numeric_limits<float>::infinity());
  for (auto& l : lambda_) l = r.finite("wavelengths");
  if (version_ <= 3) for (auto& v : rho_d_) v = r.finite("rho_d");
  else scalars(r, rho_d_, "rho_d");
  auto read_clamp = [&] {
    for (uint32_t b = 0; b < nb; ++b) {
      const float v = r.get<float>("clamp");
      if (!(v > 0)) r.fail("band ", b, " clamp = ", v, " (expected > 0 or +inf)");
      clamp_[b] = v;
    }
  };
  auto read_f_g = [&](Lobe& lobe, bool f, bool g, const std::string& what) {
    if (f) lobe.F.resize(nb * nf_);
    if (g) lobe.G.resize(nb * ng_);
    for (uint32_t b = 0; b < nb; ++b) {
      const std::string band = what + "band " + std::to_string(b);
      if (f) r.vec(lobe.F.data() + b * nf_, nf_, half_, band + " F");
      if (g) r.vec(lobe.G.data() + b * ng_, ng_, half_, band + " G");
    }
  };
  lobes_.assign(nlobes, Lobe{});
  if (version_ <= 3) {  // ρd, ρs, clamp (v2, v3), per band F (and G), D, G's basis
    Lobe& lobe = lobes_[0];
    lobe.rho_s.resize(nb);
    for (auto& v : lobe.rho_s) v = r.finite("rho_s");
    if (version_ >= 2) read_clamp();
    read_f_g(lobe, true, g_rank == 0, "");
    read_lobe_tables(r, lobe, rank, g_rank, 0, "");
  } else {  // ρd, clamp, the diffuse shape (v6), then per lobe: ranks, ρs, per band F (and G), D, G's basis
    read_clamp();
    if (version_ >= 6) {  // (version 7: 0 nodes, no shape)
      const uint32_t nq = r.get<uint32_t>("diffuse shape nodes");
      if (v8) r.get<uint32_t>("diffuse shape basis rank");  // q_rank, checked above
      q_.resize(size_t(nb) * nq);
      if (q_rank) basis(r, q_, nq, q_rank, "Q ");
      else if (nq)
        for (uint32_t b = 0; b < nb; ++b) r.vec(q_.data() + size_t(b) * nq, nq, half_, "band " + std::to_string(b) + " Q");
    }
    for (uint32_t k = 0; k < nlobes; ++k) {
      Lobe& lobe = lobes_[k];
      const std::string what = k == 0 ? std::string() : "lobe " + std::to_string(k) + " ";
      const uint32_t rk = r.get<uint32_t>("lobe D basis rank"), gk = r.get<uint32_t>("lobe G basis rank");
      const uint32_t fk = v8 ? r.get<uint32_t>("lobe F basis rank") : 0;
      scalars(r, lobe.rho_s, what + "rho_s");
      read_f_g(lobe, fk == 0, gk == 0, what);
      read_lobe_tables(r, lobe, rk, gk, fk, what);
    }
    if (version_ >= 7) r.pos += 4;  // the residual's rank (version 8: 0 for none), checked above
    if (rrank_ > 0) {  // its axes (checked above), rows, coefficients
      r.pos += 64;
      const size_t ne = size_t(rth_.n) * size_t(rph_.n) * size_t(rtd_.n) * size_t(rpd_.n);
      rbasis_.resize(ne * size_t(rrank_));
      for (int i = 0; i < rrank_; ++i) r.vec(rbasis_.data() + size_t(i) * ne, ne, half_, "residual basis row " + std::to_string(i));
      coefficients(r, rcoeffs_, uint32_t(rrank_), "residual ");
    }
  }
  // The model's rules: bands (RGB: exactly R, G, B at their nominal labels; spectral: positive,
  // increasing), every coefficient and table entry ≥ 0.
  for (uint32_t b = 0; b < nb; ++b) {
    if (kind_ == Kind::Rgb && lambda_[b] != detail::kRgbNominal[b])
      r.fail("RGB file's band ", b, " is labelled ", lambda_[b], " nm (expected 610, 550, 465)");
    if (kind_ == Kind::Spectral && (!(lambda_[b] > 0) || (b && !(lambda_[b] > lambda_[b - 1]))))
      r.fail("wavelength ", b, " = ", lambda_[b], " nm (expected > 0 and increasing)");
    if (rho_d_[b] < 0) r.fail("band ", b, " rho_d = ", rho_d_[b], " (expected >= 0)");
  }
  for (size_t e = 0; e < q_.size(); ++e)
    if (q_[e] < 0) r.fail("band ", e / size_t(g_.n), " table Q[", e % size_t(g_.n), "] = ", q_[e], " (expected >= 0)");
  for (size_t k = 0; k < lobes_.size(); ++k) {
    const std::string what = k == 0 ? std::string() : "lobe " + std::to_string(k) + " ";
    for (uint32_t b = 0; b < nb; ++b)
      if (lobes_[k].rho_s[b] < 0) r.fail(what, "band ", b, " rho_s = ", lobes_[k].rho_s[b], " (expected >= 0)");
    for (auto* t : {&lobes_[k].D, &lobes_[k].F, &lobes_[k].G}) {
      const char* name = t == &lobes_[k].D ? "D" : t == &lobes_[k].F ? "F" : "G";
      const size_t n = t->size() / nb;
      for (size_t e = 0; e < t->size(); ++e)
        if ((*t)[e] < 0) r.fail(what, "band ", e / n, " table ", name, "[", e % n, "] = ", (*t)[e], " (expected >= 0)");
    }
  }
}

}  // namespace fbrdf
