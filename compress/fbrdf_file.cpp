// Reader and writer of .fbrdf files (see fbrdf_file.h).
#include "compress/fbrdf_file.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "compress/half.h"

namespace facet::compress {

uint64_t fnv1a64(const void* data, size_t n, uint64_t h) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

uint64_t fbrdf_vec_bytes(uint64_t n, Precision p) { return p == Precision::F32 ? 4 * n : 4 + 2 * n; }

uint64_t fbrdf_basis_bytes(uint64_t rank, uint64_t entries, uint64_t nb, Precision p, uint32_t version) {
  return rank * fbrdf_vec_bytes(entries, p) + (version >= 8 ? rank * fbrdf_vec_bytes(nb, p) : 4 * nb * rank);
}

bool fbrdf_needs_version_8(const std::vector<LobeBases>& bases) {
  for (const auto& lb : bases)
    if (lb.f.rank > 0 || lb.q.rank > 0) return true;
  return false;
}

namespace {

constexpr size_t kHeaderV4 = 8 + 4 + 4 + 4 + 4 + 7 * 16;  // magic, version, bands, flags, lobes, axes
constexpr uint64_t kMaxFile = uint64_t(1) << 32;
constexpr uint32_t kMaxBands = 100000, kMaxText = 1u << 24;

struct Writer {
  std::string buf;
  template <typename T>
  void put(T v) { buf.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void bytes(const std::string& s) {
    put(uint32_t(s.size()));
    buf += s;
  }
  void vec(const std::vector<float>& v, Precision p) {
    if (p == Precision::F32) {
      for (float x : v) put(x);
      return;
    }
    float s = half_scale(v);
    put(s);
    for (float x : v) put(float_to_half(x / s));
  }
};


void put_axis(Writer& w, const Axis& a) {
  w.put(uint32_t(a.n));
  w.put(uint8_t(a.spacing));
  w.put(uint8_t(a.nodes));
  w.put(uint8_t(a.periodic ? 1 : 0));
  w.put(uint8_t(0));
  w.put(a.lo);
  w.put(a.hi);
}

struct Reader {
  const std::string& path;
  const std::vector<char>& data;
  size_t pos = 0;
  void need(size_t n, const char* field) {
    if (data.size() - pos < n)
      fail(path, ": truncated at byte ", pos, " reading ", field, " (", n, " bytes needed, ",
           data.size() - pos, " left)");
  }
  template <typename T>
  T get(const char* field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  float finite(const char* field) {
    float v = get<float>(field);
    if (!std::isfinite(v)) fail(path, ": field ", field, " is not finite (", v, ")");
    return v;
  }
  std::string text(const char* field) {
    uint32_t n = get<uint32_t>(field);
    if (n > kMaxText) fail(path, ": field ", field, " length ", n, " exceeds ", kMaxText);
    need(n, field);
    std::string s(data.data() + pos, n);
    pos += n;
    return s;
  }
  std::vector<float> vec(size_t n, Precision p, const std::string& field) {
    need(fbrdf_vec_bytes(n, p), field.c_str());
    std::vector<float> v(n);
    float s = 1;
    if (p == Precision::F16) {
      s = get<float>(field.c_str());
      if (!std::isfinite(s) || !(s > 0)) fail(path, ": ", field, " scale is ", s, " (expected finite, > 0)");
    }
    for (size_t k = 0; k < n; ++k) {
      float x = p == Precision::F32 ? get<float>(field.c_str()) : half_to_float(get<uint16_t>(field.c_str())) * s;
      if (!std::isfinite(x)) fail(path, ": ", field, "[", k, "] is not finite");
      v[k] = x;
    }
    return v;
  }
};

Axis get_axis(Reader& r, const char* name) {
  Axis a;
  std::string f = std::string("axis ") + name;
  uint32_t n = r.get<uint32_t>(f.c_str());
  if (n < 1 || n > 4096) fail(r.path, ": ", f, " has ", n, " nodes (expected 1..4096)");
  a.n = int(n);
  uint8_t sp = r.get<uint8_t>(f.c_str()), nd = r.get<uint8_t>(f.c_str()), per = r.get<uint8_t>(f.c_str());
  r.get<uint8_t>(f.c_str());
  if (sp > 1) fail(r.path, ": ", f, " spacing ", int(sp), " (expected 0 uniform or 1 sqrt)");
  if (nd > 1) fail(r.path, ": ", f, " node placement ", int(nd), " (expected 0 or 1)");
  if (per > 1) fail(r.path, ": ", f, " periodic flag ", int(per), " (expected 0 or 1)");
  a.spacing = Spacing(sp);
  a.nodes = Nodes(nd);
  a.periodic = per == 1;
  a.lo = r.finite((f + " lo").c_str());
  a.hi = r.finite((f + " hi").c_str());
  return a;
}

}  // namespace

namespace {

// The version a model needs: 8 with a spectral basis for F or Q (its layout holds every other
// feature too), 7 with a residual, 6 with a diffuse shape, 5 with a narrowing table, else 4
// (read by every reader since lobes).
uint32_t version_for(const FactoredModel& m, const std::vector<LobeBases>& bases) {
  if (fbrdf_needs_version_8(bases)) return 8;
  return !m.residual.empty() ? 7 : m.has_diffuse_shape() ? 6 : m.grid.narrowing.empty() ? 4 : 5;
}
constexpr uint64_t kAxisBytes = 16;
// Bytes of a per-band scalar (ρd, ρs): version 8 one vec over the bands, before nb × f32.
uint64_t scalar_bytes(uint64_t nb, Precision p, uint32_t v) { return v >= 8 ? fbrdf_vec_bytes(nb, p) : 4 * nb; }
// Bytes of the residual section (version 7: rank, 4 axes, basis rows, coefficients; version
// 8: the rank alone where there is none).
uint64_t residual_bytes(const FactoredModel& m, Precision p, uint32_t v) {
  if (m.residual.empty()) return v >= 8 ? 4 : 0;
  return 4 + 4 * kAxisBytes + fbrdf_basis_bytes(uint64_t(m.residual.rank), m.residual.size(), m.bands.size(), p, v);
}
// Bytes of the narrowing table (version 5 on: its entry count and entries).
uint64_t narrowing_bytes(const FactoredModel& m, uint32_t v) { return v >= 5 ? 4 + 4 * m.grid.narrowing.size() : 0; }
// Bytes of the diffuse shape (version 6: its node count and every band's Q; version 8: and
// Q's basis rank, Q per band or as a basis).
uint64_t diffuse_shape_bytes(const FactoredModel& m, Precision p, uint32_t v, const DBasis& q) {
  if (v < 6) return 0;  // version 7 without a shape: the count (0) alone
  const uint64_t nb = m.bands.size(), nq = uint64_t(m.grid.g.n);
  uint64_t n = v >= 8 ? 8 : 4;
  if (m.has_diffuse_shape()) n += q.rank ? fbrdf_basis_bytes(uint64_t(q.rank), nq, nb, p, v) : nb * fbrdf_vec_bytes(nq, p);
  return n;
}

// Bytes of one lobe's section after its rank fields (version 4 on; versions 1–3: the one
// lobe's ρs, F, G and D): ρs (version 8: a vec), F and G per band or as bases, D.
uint64_t lobe_bytes(uint64_t nb, uint64_t nd, uint64_t ng, uint64_t nf, Precision p, uint64_t rank, uint64_t g_rank,
                    uint64_t f_rank, uint32_t v) {
  uint64_t n = scalar_bytes(nb, p, v);  // ρs
  n += f_rank ? fbrdf_basis_bytes(f_rank, nf, nb, p, v) : nb * fbrdf_vec_bytes(nf, p);
  n += g_rank ? fbrdf_basis_bytes(g_rank, ng, nb, p, v) : nb * fbrdf_vec_bytes(ng, p);
  n += rank ? fbrdf_basis_bytes(rank, nd, nb, p, v) : nb * fbrdf_vec_bytes(nd, p);
  return n;
}
// The bytes of a lobe's rank fields: D's and G's (version 4 on), and F's (version 8).
uint64_t rank_field_bytes(uint32_t v) { return v >= 8 ? 12 : 8; }

// The bases to write: one entry per lobe (rank 0 where none), checked against the model.
std::vector<LobeBases> bases_for(const FactoredModel& m, const std::vector<LobeBases>& given, const std::string& path) {
  std::vector<LobeBases> out(m.lobes());
  if (!given.empty() && given.size() != m.lobes())
    fail(path, ": ", given.size(), " lobes' spectral bases for a model of ", m.lobes(), " lobes");
  for (size_t k = 0; k < given.size(); ++k) out[k] = given[k];
  for (size_t k = 0; k < out.size(); ++k) {
    auto check = [&](const DBasis& b, size_t entries, const char* name) {
      if (b.rank > 0 && (b.entries != int(entries) || b.coeffs.size() != m.bands.size() * size_t(b.rank) ||
                         b.basis.size() != entries * size_t(b.rank)))
        fail(path, ": lobe ", k, ": ", name, "'s spectral basis does not match the model's ", name, " size or band count");
    };
    check(out[k].d, m.grid.d_size(), "D");
    check(out[k].g, m.grid.g_size(), "G");
    check(out[k].f, m.grid.f_size(), "F");
    check(out[k].q, size_t(m.grid.g.n), "Q");
    if (out[k].q.rank > 0 && (k > 0 || !m.has_diffuse_shape()))
      fail(path, ": lobe ", k, ": a spectral basis for the diffuse shape Q, which only lobe 0 of a model with one has");
  }
  return out;
}

// Basis rows of `entries` values each (rows.size() / entries of them), then the coefficients.
void put_rows(Writer& w, const std::vector<float>& rows, size_t entries, const std::vector<float>& coeffs, Precision p) {
  for (size_t at = 0; at + entries <= rows.size() && entries > 0; at += entries)
    w.vec(std::vector<float>(rows.begin() + long(at), rows.begin() + long(at + entries)), p);
  for (float c : coeffs) w.put(c);
}
void put_basis(Writer& w, const DBasis& b, Precision p) { put_rows(w, b.basis, size_t(b.entries), b.coeffs, p); }
// Version 8: the rows, then each row's coefficients over the bands as one vec.
void put_basis_v8(Writer& w, const std::vector<float>& rows, size_t entries, const std::vector<float>& coeffs,
                  size_t rank, Precision p) {
  put_rows(w, rows, entries, {}, p);
  const size_t nb = rank ? coeffs.size() / rank : 0;
  std::vector<float> column(nb);
  for (size_t i = 0; i < rank; ++i) {
    for (size_t b = 0; b < nb; ++b) column[b] = coeffs[b * rank + i];
    w.vec(column, p);
  }
}
void put_basis(Writer& w, const DBasis& b, Precision p, uint32_t v) {
  if (v >= 8) put_basis_v8(w, b.basis, size_t(b.entries), b.coeffs, size_t(b.rank), p);
  else put_basis(w, b, p);
}
// A per-band scalar: version 8 a vec over the bands, before nb × f32.
template <class Get>
void put_scalars(Writer& w, const std::vector<BandTables>& bands, Precision p, uint32_t v, Get get) {
  std::vector<float> x;
  for (const auto& t : bands) x.push_back(get(t));
  if (v >= 8) w.vec(x, p);
  else
    for (float f : x) w.put(f);
}

}  // namespace

uint64_t fbrdf_size(const FactoredModel& m, Precision p, const std::vector<LobeBases>& given,
                    const std::string& summary) {
  std::vector<LobeBases> bases = bases_for(m, given, "fbrdf_size");
  const uint32_t v = version_for(m, bases);
  const uint64_t nb = m.bands.size();
  uint64_t n = kHeaderV4 + narrowing_bytes(m, v) + 4 + m.source.size() + 4 + summary.size() +
               8 * nb + scalar_bytes(nb, p, v) +  // wavelengths and clamp, ρd
               diffuse_shape_bytes(m, p, v, bases[0].q) + residual_bytes(m, p, v);
  for (const auto& lb : bases)
    n += rank_field_bytes(v) + lobe_bytes(nb, m.grid.d_size(), m.grid.g_size(), m.grid.f_size(), p,
                                          uint64_t(lb.d.rank), uint64_t(lb.g.rank), uint64_t(lb.f.rank), v);
  return n + 8;
}

uint64_t fbrdf_size(const FactoredModel& m, Precision p, const DBasis* basis, const std::string& summary,
                    const DBasis* g_basis) {
  return fbrdf_size(m, p, one_lobe_bases(m, basis, g_basis), summary);
}

std::vector<LobeBases> one_lobe_bases(const FactoredModel& m, const DBasis* basis, const DBasis* g_basis) {
  if (!basis && !g_basis) return {};
  std::vector<LobeBases> out(m.lobes());
  if (basis) out[0].d = *basis;
  if (g_basis) out[0].g = *g_basis;
  return out;
}

void write_fbrdf(const std::string& path, const FactoredModel& m, Precision p, const std::vector<LobeBases>& given,
                 const std::string& summary) {
  m.validate(path);
  std::vector<LobeBases> bases = bases_for(m, given, path);
  const uint32_t v = version_for(m, bases);
  Writer w;
  w.buf.append(kFbrdfMagic, 8);
  w.put(v);
  w.put(uint32_t(m.bands.size()));
  w.put(uint8_t(m.kind == BandKind::Rgb ? 1 : 0));
  w.put(uint8_t(m.two_sided ? 1 : 0));
  w.put(uint8_t(p));
  w.put(uint8_t(0));
  w.put(uint32_t(m.lobes()));
  for (const Axis* a :
       {&m.grid.theta_h, &m.grid.phi_h, &m.grid.theta_d, &m.grid.phi_d, &m.grid.g, &m.grid.g_phi, &m.grid.f_phi})
    put_axis(w, *a);
  if (v >= 5) {
    w.put(uint32_t(m.grid.narrowing.size()));
    for (float x : m.grid.narrowing) w.put(x);
  }
  w.bytes(m.source);
  w.bytes(summary);
  for (float l : m.wavelengths) w.put(l);
  put_scalars(w, m.bands, p, v, [](const BandTables& t) { return t.rho_d; });
  for (const auto& t : m.bands) w.put(t.fr_max);
  if (v >= 6) {  // version 7 on: 0 nodes where the model has no diffuse shape
    w.put(uint32_t(m.has_diffuse_shape() ? m.grid.g.n : 0));
    const DBasis& qb = bases[0].q;
    if (v >= 8) w.put(uint32_t(qb.rank));
    if (qb.rank > 0) put_basis(w, qb, p, v);
    else if (m.has_diffuse_shape())
      for (const auto& t : m.bands) w.vec(t.Q, p);
  }
  for (size_t k = 0; k < m.lobes(); ++k) {
    const std::vector<BandTables>& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    const DBasis& db = bases[k].d;
    const DBasis& gb = bases[k].g;
    const DBasis& fb = bases[k].f;
    w.put(uint32_t(db.rank));
    w.put(uint32_t(gb.rank));
    if (v >= 8) w.put(uint32_t(fb.rank));
    put_scalars(w, lobe, p, v, [](const BandTables& t) { return t.rho_s; });
    for (const auto& t : lobe) {
      if (fb.rank == 0) w.vec(t.F, p);
      if (gb.rank == 0) w.vec(t.G, p);
    }
    if (db.rank > 0) put_basis(w, db, p, v);
    else
      for (const auto& t : lobe) w.vec(t.D, p);
    if (fb.rank > 0) put_basis(w, fb, p, v);
    if (gb.rank > 0) put_basis(w, gb, p, v);
  }
  if (!m.residual.empty()) {
    const ResidualTable& r = m.residual;
    w.put(uint32_t(r.rank));
    for (const Axis* a : {&r.theta_h, &r.phi_h, &r.theta_d, &r.phi_d}) put_axis(w, *a);
    if (v >= 8) put_basis_v8(w, r.basis, r.size(), r.coeffs, size_t(r.rank), p);
    else put_rows(w, r.basis, r.size(), r.coeffs, p);
  } else if (v >= 8) {
    w.put(uint32_t(0));
  }
  w.put(fnv1a64(w.buf.data(), w.buf.size()));
  write_file_atomic(path, w.buf.data(), w.buf.size());
}

void write_fbrdf(const std::string& path, const FactoredModel& m, Precision p, const DBasis* basis,
                 const std::string& summary, const DBasis* g_basis) {
  write_fbrdf(path, m, p, one_lobe_bases(m, basis, g_basis), summary);
}

namespace {

// A spectral basis as stored: `rank` rows of `entries`, then its coefficients (version 8: one
// vec over the bands per row; before: bands × rank f32).
DBasis read_basis(Reader& r, Precision p, uint32_t nb, uint32_t rank, uint64_t entries, const std::string& what,
                  uint32_t version) {
  DBasis basis;
  basis.rank = int(rank);
  basis.entries = int(entries);
  for (uint32_t i = 0; i < rank; ++i) {
    auto row = r.vec(entries, p, str(what, "basis row ", i));
    basis.basis.insert(basis.basis.end(), row.begin(), row.end());
  }
  basis.coeffs.resize(size_t(nb) * rank);
  if (version >= 8) {
    for (uint32_t i = 0; i < rank; ++i) {
      const std::vector<float> column = r.vec(nb, p, str(what, "basis coefficients of row ", i));
      for (uint32_t b = 0; b < nb; ++b) basis.coeffs[size_t(b) * rank + i] = column[b];
    }
  } else {
    for (auto& v : basis.coeffs) v = r.finite((what + "basis coefficients").c_str());
  }
  return basis;
}

// One lobe's D, F and G tables of every band stored as bases (D: or per band), rebuilt (G then
// put in the fit's shape, as the fit did).
void read_bases(Reader& r, FbrdfContents& c, std::vector<BandTables>& lobe, uint32_t rank, uint32_t g_rank,
                uint32_t f_rank, const std::string& what) {
  const FactoredModel& m = c.model;
  const uint32_t nb = uint32_t(lobe.size());
  if (rank == 0) {
    for (uint32_t b = 0; b < nb; ++b) lobe[b].D = r.vec(m.grid.d_size(), c.precision, str(what, "band ", b, " D"));
  } else {
    DBasis basis = read_basis(r, c.precision, nb, rank, m.grid.d_size(), what, c.version);
    for (uint32_t b = 0; b < nb; ++b) lobe[b].D = reconstruct_d(basis, b);
  }
  if (f_rank) {
    DBasis basis = read_basis(r, c.precision, nb, f_rank, m.grid.f_size(), what + "F ", c.version);
    for (uint32_t b = 0; b < nb; ++b) lobe[b].F = reconstruct_d(basis, b);
  }
  if (g_rank) {
    DBasis basis = read_basis(r, c.precision, nb, g_rank, m.grid.g_size(), what + "G ", c.version);
    for (uint32_t b = 0; b < nb; ++b) {
      lobe[b].G = reconstruct_d(basis, b);
      project_g_shape(lobe[b].G, m.grid);
    }
  }
}

// A per-band scalar (version 8: a vec over the bands; before: nb × f32).
std::vector<float> read_scalars(Reader& r, FbrdfContents& c, uint32_t nb, const std::string& field) {
  if (c.version >= 8) return r.vec(nb, c.precision, field);
  std::vector<float> x(nb);
  for (auto& v : x) v = r.finite(field.c_str());
  return x;
}

// Versions 1 to 3: one lobe; ρd, ρs, clamp (version 2 on), per band F and G, then D, then G's
// basis (version 3).
void read_payload_v1_3(Reader& r, FbrdfContents& c, uint32_t nb, uint32_t rank, uint32_t g_rank) {
  FactoredModel& m = c.model;
  m.bands.resize(nb);
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_d = r.finite("rho_d");
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_s = r.finite("rho_s");
  if (c.version >= 2)
    for (uint32_t b = 0; b < nb; ++b) {
      float v = r.get<float>("clamp");
      if (!(v > 0)) fail(r.path, ": band ", b, " clamp = ", v, " (expected > 0 or +inf)");
      m.bands[b].fr_max = v;
    }
  for (uint32_t b = 0; b < nb; ++b) {
    m.bands[b].F = r.vec(m.grid.f_size(), c.precision, str("band ", b, " F"));
    if (!g_rank) m.bands[b].G = r.vec(m.grid.g_size(), c.precision, str("band ", b, " G"));
  }
  read_bases(r, c, m.bands, rank, g_rank, 0, "");
}

// Version 4 on: ρd and the clamp per band, the diffuse shape (version 6), then each lobe: its
// ranks, ρs, per band F and G (those without a basis), D, F's and G's bases.
void read_payload_v4(Reader& r, FbrdfContents& c, uint32_t nb, uint32_t lobes) {
  FactoredModel& m = c.model;
  m.bands.resize(nb);
  const std::vector<float> rho_d = read_scalars(r, c, nb, "rho_d");
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_d = rho_d[b];
  for (uint32_t b = 0; b < nb; ++b) {
    float v = r.get<float>("clamp");
    if (!(v > 0)) fail(r.path, ": band ", b, " clamp = ", v, " (expected > 0 or +inf)");
    m.bands[b].fr_max = v;
  }
  if (c.version >= 6) {  // the diffuse shape (its node count and rank were checked against the file's size)
    const uint32_t nq = r.get<uint32_t>("diffuse shape nodes");
    const uint32_t rq = c.version >= 8 ? r.get<uint32_t>("diffuse shape basis rank") : 0;
    c.q_rank = int(rq);
    if (rq) {
      DBasis basis = read_basis(r, c.precision, nb, rq, nq, "Q ", c.version);
      for (uint32_t b = 0; b < nb; ++b) m.bands[b].Q = reconstruct_d(basis, b);
    } else if (nq) {
      for (uint32_t b = 0; b < nb; ++b) m.bands[b].Q = r.vec(nq, c.precision, str("band ", b, " Q"));
    }
  }
  m.extra_lobes.assign(lobes - 1, std::vector<BandTables>(nb));
  for (uint32_t k = 0; k < lobes; ++k) {
    std::vector<BandTables>& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    const std::string what = k == 0 ? std::string() : str("lobe ", k, " ");
    const uint32_t rank = r.get<uint32_t>("lobe D basis rank"), g_rank = r.get<uint32_t>("lobe G basis rank");
    const uint32_t f_rank = c.version >= 8 ? r.get<uint32_t>("lobe F basis rank") : 0;
    c.lobe_ranks.push_back({int(rank), int(g_rank)});
    c.lobe_f_ranks.push_back(int(f_rank));
    const std::vector<float> rho_s = read_scalars(r, c, nb, what + "rho_s");
    for (uint32_t b = 0; b < nb; ++b) lobe[b].rho_s = rho_s[b];
    for (uint32_t b = 0; b < nb; ++b) {
      if (!f_rank) lobe[b].F = r.vec(m.grid.f_size(), c.precision, str(what, "band ", b, " F"));
      if (!g_rank) lobe[b].G = r.vec(m.grid.g_size(), c.precision, str(what, "band ", b, " G"));
    }
    read_bases(r, c, lobe, rank, g_rank, f_rank, what);
  }
}

}  // namespace

std::vector<char> read_fbrdf_file(const std::string& path) {
  std::error_code ec;
  uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, ": cannot open file (", ec.message(), ")");
  if (size > kMaxFile) fail(path, ": file is ", size, " bytes (an .fbrdf is at most ", kMaxFile, ")");
  std::vector<char> data(size);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open file");
  in.read(data.data(), std::streamsize(size));
  if (uint64_t(in.gcount()) != size) fail(path, ": short read");
  return data;
}

FbrdfContents read_fbrdf(const std::string& path) { return read_fbrdf_bytes(path, read_fbrdf_file(path)); }

FbrdfContents read_fbrdf_bytes(const std::string& path, const std::vector<char>& data) {
  const uint64_t size = data.size();
  Reader r{path, data};
  r.need(8, "magic");
  if (std::memcmp(data.data(), kFbrdfMagic, 8) != 0) fail(path, ": bad magic (expected \"FBRDF\\0\\0\\0\")");
  r.pos = 8;
  uint32_t version = r.get<uint32_t>("version");
  if (version < 1 || version > kFbrdfVersion)
    fail(path, ": version ", version, " (this reader knows versions 1 to ", kFbrdfVersion, ")");
  uint32_t nb = r.get<uint32_t>("band count");
  if (nb < 1 || nb > kMaxBands) fail(path, ": band count ", nb, " (expected 1..", kMaxBands, ")");
  uint8_t kind = r.get<uint8_t>("band kind"), two = r.get<uint8_t>("two-sided flag");
  uint8_t prec = r.get<uint8_t>("precision"), reserved = r.get<uint8_t>("reserved byte");
  if (kind > 1) fail(path, ": band kind ", int(kind), " (expected 0 spectral or 1 RGB)");
  if (two > 1) fail(path, ": two-sided flag ", int(two), " (expected 0 or 1)");
  if (prec > 1) fail(path, ": precision ", int(prec), " (expected 0 f32 or 1 f16)");
  if (reserved != 0) fail(path, ": reserved byte is ", int(reserved), " (expected 0)");
  if (kind == 1 && nb != 3) fail(path, ": RGB file with ", nb, " bands (expected 3)");
  uint32_t rank = 0, g_rank = 0, lobes = 1;
  if (version <= 3) {
    rank = r.get<uint32_t>("basis rank");
    if (rank > nb) fail(path, ": basis rank ", rank, " exceeds the band count ", nb);
    g_rank = version >= 3 ? r.get<uint32_t>("G basis rank") : 0;
    if (g_rank > nb) fail(path, ": G basis rank ", g_rank, " exceeds the band count ", nb);
  } else {
    lobes = r.get<uint32_t>("lobe count");
    if (lobes < 1 || lobes > kMaxLobes) fail(path, ": lobe count ", lobes, " (expected 1..", kMaxLobes, ")");
  }
  FbrdfContents c;
  c.file_bytes = size;
  c.version = version;
  c.precision = Precision(prec);
  FactoredModel& m = c.model;
  m.kind = kind == 1 ? BandKind::Rgb : BandKind::Spectral;
  m.two_sided = two == 1;
  m.grid.theta_h = get_axis(r, "theta_h");
  m.grid.phi_h = get_axis(r, "phi_h");
  m.grid.theta_d = get_axis(r, "theta_d");
  m.grid.phi_d = get_axis(r, "phi_d");
  m.grid.g = get_axis(r, "G");
  if (version >= 3) m.grid.g_phi = get_axis(r, "G azimuth");
  if (version >= 4) m.grid.f_phi = get_axis(r, "F azimuth");
  if (version >= 5) {
    const uint32_t nw = r.get<uint32_t>("narrowing entries");
    if (nw != uint32_t(m.grid.theta_d.n) && !(version >= 6 && nw == 0))
      fail(path, ": the narrowing table has ", nw, " entries, expected one per theta_d node (", m.grid.theta_d.n, ")");
    m.grid.narrowing.resize(nw);
    for (auto& x : m.grid.narrowing) x = r.finite("narrowing factor");
  }
  validate_grid(m.grid, path);
  m.source = r.text("source description");
  c.summary = r.text("fit summary");
  // Everything that follows has a size fixed by the header (and, in version 4, by each lobe's
  // two ranks): check it before allocating.
  const uint64_t nd = m.grid.d_size(), ng = m.grid.g_size(), ntd = m.grid.f_size();
  uint64_t rest;
  const Precision p = c.precision;
  auto peek_u32 = [&](uint64_t at) {
    uint32_t x;
    std::memcpy(&x, data.data() + at, 4);
    return x;
  };
  if (version <= 3) {
    rest = 4ull * nb + (version >= 2 ? 8ull : 4ull) * nb + lobe_bytes(nb, nd, ng, ntd, p, rank, g_rank, 0, version) + 8;
  } else {
    rest = 8ull * nb + scalar_bytes(nb, p, version);  // wavelengths, clamp; ρd
    if (version >= 6) {
      const uint64_t at = r.pos + rest, fields = version >= 8 ? 8 : 4;
      if (data.size() < at + fields)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + fields,
             " (truncated or corrupt; the diffuse shape's node count would be at byte ", at, ")");
      const uint32_t nq = peek_u32(at), rq = version >= 8 ? peek_u32(at + 4) : 0;
      if (nq != uint32_t(m.grid.g.n) && !(version >= 7 && nq == 0))
        fail(path, ": the diffuse shape has ", nq, " nodes, expected one per G elevation node (", m.grid.g.n,
             version >= 7 ? ", or 0 for none)" : ")");
      if (rq > nb || (rq && !nq))
        fail(path, ": the diffuse shape's basis rank is ", rq, " (expected 0..", nq ? nb : 0, ")");
      rest += fields + (rq ? fbrdf_basis_bytes(rq, nq, nb, p, version) : nq ? uint64_t(nb) * fbrdf_vec_bytes(nq, p) : 0);
    }
    for (uint32_t k = 0; k < lobes; ++k) {
      const uint64_t at = r.pos + rest, fields = rank_field_bytes(version);
      if (data.size() < at + fields)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + fields,
             " (truncated or corrupt; lobe ", k, "'s basis ranks would be at byte ", at, ")");
      const uint32_t rk = peek_u32(at), gk = peek_u32(at + 4), fk = version >= 8 ? peek_u32(at + 8) : 0;
      if (rk > nb) fail(path, ": lobe ", k, " D basis rank ", rk, " exceeds the band count ", nb);
      if (gk > nb) fail(path, ": lobe ", k, " G basis rank ", gk, " exceeds the band count ", nb);
      if (fk > nb) fail(path, ": lobe ", k, " F basis rank ", fk, " exceeds the band count ", nb);
      rest += fields + lobe_bytes(nb, nd, ng, ntd, p, rk, gk, fk, version);
      if (rest > data.size()) break;  // the size check below names it
    }
    if (version >= 7 && rest <= data.size()) {
      // The residual: its rank and axes, read here (a copy of the reader at that offset) to
      // size its tables before anything is allocated (version 8: rank 0, none, and no axes).
      const uint64_t at = r.pos + rest;
      if (data.size() < at + 4)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + 4,
             " (truncated or corrupt; the residual's rank would be at byte ", at, ")");
      const uint32_t rank = peek_u32(at);
      if ((rank < 1 && version < 8) || int(rank) > kMaxResidualRank)
        fail(path, ": residual rank ", rank, " (expected ", version < 8 ? 1 : 0, "..", kMaxResidualRank, ")");
      rest += 4;
      if (rank > 0) {
        if (data.size() < at + 4 + 4 * kAxisBytes)
          fail(path, ": file is ", size, " bytes but its header implies at least ", at + 4 + 4 * kAxisBytes,
               " (truncated or corrupt; the residual's axes would be at byte ", at + 4, ")");
        Reader rr{path, data, size_t(at + 4)};
        ResidualTable& res = m.residual;
        res.theta_h = get_axis(rr, "residual theta_h");
        res.phi_h = get_axis(rr, "residual phi_h");
        res.theta_d = get_axis(rr, "residual theta_d");
        res.phi_d = get_axis(rr, "residual phi_d");
        res.rank = int(rank);
        if (res.size() > (uint64_t(1) << 26))
          fail(path, ": residual grid of ", res.size(), " nodes (at most ", uint64_t(1) << 26, ")");
        rest += 4 * kAxisBytes + fbrdf_basis_bytes(rank, res.size(), nb, p, version);
      }
    }
    rest += 8;
  }
  if (uint64_t(data.size() - r.pos) != rest)
    fail(path, ": file is ", size, " bytes but its header implies ", r.pos + rest, " (truncated or corrupt)");
  uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (stored != fnv1a64(data.data(), data.size() - 8)) fail(path, ": checksum mismatch (the file is corrupt)");
  m.wavelengths.resize(nb);
  for (uint32_t b = 0; b < nb; ++b) m.wavelengths[b] = r.finite("wavelengths");
  if (version <= 3) {
    read_payload_v1_3(r, c, nb, rank, g_rank);
    c.lobe_ranks.push_back({int(rank), int(g_rank)});
  } else {
    read_payload_v4(r, c, nb, lobes);
    if (version >= 7) {
      ResidualTable& res = m.residual;
      r.pos += 4;  // the rank, read above
      if (res.rank > 0) {
        r.pos += 4 * kAxisBytes;  // and the axes
        DBasis b = read_basis(r, c.precision, nb, uint32_t(res.rank), res.size(), "residual ", version);
        res.basis = std::move(b.basis);
        res.coeffs = std::move(b.coeffs);
      }
    }
  }
  c.rank = c.lobe_ranks[0].first;
  c.g_rank = c.lobe_ranks[0].second;
  m.validate(path);
  return c;
}

}  // namespace facet::compress
