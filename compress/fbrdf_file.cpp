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

uint64_t vec_bytes(uint64_t n, Precision p) { return p == Precision::F32 ? 4 * n : 4 + 2 * n; }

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
    need(vec_bytes(n, p), field.c_str());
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

// The version a model needs: 7 with a residual, 6 with a diffuse shape, 5 with a narrowing
// table, else 4 (read by every reader since lobes).
uint32_t version_for(const FactoredModel& m) {
  return !m.residual.empty() ? 7 : m.has_diffuse_shape() ? 6 : m.grid.narrowing.empty() ? 4 : 5;
}
constexpr uint64_t kAxisBytes = 16;
// Bytes of the residual section (version 7: rank, 4 axes, basis rows, coefficients).
uint64_t residual_bytes(const FactoredModel& m, Precision p) {
  if (m.residual.empty()) return 0;
  const uint64_t r = uint64_t(m.residual.rank);
  return 4 + 4 * kAxisBytes + r * vec_bytes(m.residual.size(), p) + 4 * r * m.bands.size();
}
// Bytes of the narrowing table (version 5 on: its entry count and entries).
uint64_t narrowing_bytes(const FactoredModel& m) { return version_for(m) >= 5 ? 4 + 4 * m.grid.narrowing.size() : 0; }
// Bytes of the diffuse shape (version 6: its node count and every band's Q).
uint64_t diffuse_shape_bytes(const FactoredModel& m, Precision p) {
  if (version_for(m) < 6) return 0;  // version 7 without a shape: the count (0) alone
  return 4 + (m.has_diffuse_shape() ? m.bands.size() * vec_bytes(uint64_t(m.grid.g.n), p) : 0);
}

// Bytes of one lobe's section in a version 4 file (after its two rank fields); nf: F entries.
uint64_t lobe_bytes(uint64_t nb, uint64_t nd, uint64_t ng, uint64_t ntd, Precision p, uint64_t rank, uint64_t g_rank) {
  uint64_t n = 4 * nb + nb * vec_bytes(ntd, p);  // ρs, F
  n += g_rank ? g_rank * vec_bytes(ng, p) + 4 * nb * g_rank : nb * vec_bytes(ng, p);
  n += rank ? rank * vec_bytes(nd, p) + 4 * nb * rank : nb * vec_bytes(nd, p);
  return n;
}

// The bases to write: one entry per lobe (rank 0 where none), checked against the model.
std::vector<LobeBases> bases_for(const FactoredModel& m, const std::vector<LobeBases>& given, const std::string& path) {
  std::vector<LobeBases> out(m.lobes());
  if (!given.empty() && given.size() != m.lobes())
    fail(path, ": ", given.size(), " lobes' spectral bases for a model of ", m.lobes(), " lobes");
  for (size_t k = 0; k < given.size(); ++k) out[k] = given[k];
  for (size_t k = 0; k < out.size(); ++k) {
    const DBasis& d = out[k].d;
    const DBasis& g = out[k].g;
    if (d.rank > 0 && (d.entries != int(m.grid.d_size()) || d.coeffs.size() != m.bands.size() * size_t(d.rank)))
      fail(path, ": lobe ", k, ": D's spectral basis does not match the model's D size or band count");
    if (g.rank > 0 && (g.entries != int(m.grid.g_size()) || g.coeffs.size() != m.bands.size() * size_t(g.rank)))
      fail(path, ": lobe ", k, ": G's spectral basis does not match the model's G size or band count");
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

}  // namespace

uint64_t fbrdf_size(const FactoredModel& m, Precision p, const std::vector<LobeBases>& given,
                    const std::string& summary) {
  std::vector<LobeBases> bases = bases_for(m, given, "fbrdf_size");
  const uint64_t nb = m.bands.size();
  uint64_t n = kHeaderV4 + narrowing_bytes(m) + 4 + m.source.size() + 4 + summary.size() + 12 * nb +  // wavelengths, ρd, clamp
               diffuse_shape_bytes(m, p) + residual_bytes(m, p);
  for (const auto& lb : bases)
    n += 8 + lobe_bytes(nb, m.grid.d_size(), m.grid.g_size(), m.grid.f_size(), p, uint64_t(lb.d.rank),
                        uint64_t(lb.g.rank));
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
  Writer w;
  w.buf.append(kFbrdfMagic, 8);
  w.put(version_for(m));
  w.put(uint32_t(m.bands.size()));
  w.put(uint8_t(m.kind == BandKind::Rgb ? 1 : 0));
  w.put(uint8_t(m.two_sided ? 1 : 0));
  w.put(uint8_t(p));
  w.put(uint8_t(0));
  w.put(uint32_t(m.lobes()));
  for (const Axis* a :
       {&m.grid.theta_h, &m.grid.phi_h, &m.grid.theta_d, &m.grid.phi_d, &m.grid.g, &m.grid.g_phi, &m.grid.f_phi})
    put_axis(w, *a);
  if (version_for(m) >= 5) {
    w.put(uint32_t(m.grid.narrowing.size()));
    for (float x : m.grid.narrowing) w.put(x);
  }
  w.bytes(m.source);
  w.bytes(summary);
  for (float l : m.wavelengths) w.put(l);
  for (const auto& t : m.bands) w.put(t.rho_d);
  for (const auto& t : m.bands) w.put(t.fr_max);
  if (version_for(m) >= 6) {  // version 7: 0 nodes where the model has no diffuse shape
    w.put(uint32_t(m.has_diffuse_shape() ? m.grid.g.n : 0));
    if (m.has_diffuse_shape())
      for (const auto& t : m.bands) w.vec(t.Q, p);
  }
  for (size_t k = 0; k < m.lobes(); ++k) {
    const std::vector<BandTables>& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    const DBasis& db = bases[k].d;
    const DBasis& gb = bases[k].g;
    w.put(uint32_t(db.rank));
    w.put(uint32_t(gb.rank));
    for (const auto& t : lobe) w.put(t.rho_s);
    for (const auto& t : lobe) {
      w.vec(t.F, p);
      if (gb.rank == 0) w.vec(t.G, p);
    }
    if (db.rank > 0) put_basis(w, db, p);
    else
      for (const auto& t : lobe) w.vec(t.D, p);
    if (gb.rank > 0) put_basis(w, gb, p);
  }
  if (!m.residual.empty()) {
    const ResidualTable& r = m.residual;
    w.put(uint32_t(r.rank));
    for (const Axis* a : {&r.theta_h, &r.phi_h, &r.theta_d, &r.phi_d}) put_axis(w, *a);
    put_rows(w, r.basis, r.size(), r.coeffs, p);
  }
  w.put(fnv1a64(w.buf.data(), w.buf.size()));
  write_file_atomic(path, w.buf.data(), w.buf.size());
}

void write_fbrdf(const std::string& path, const FactoredModel& m, Precision p, const DBasis* basis,
                 const std::string& summary, const DBasis* g_basis) {
  write_fbrdf(path, m, p, one_lobe_bases(m, basis, g_basis), summary);
}

namespace {

// A spectral basis as stored: `rank` rows of `entries`, then bands × rank coefficients.
DBasis read_basis(Reader& r, Precision p, uint32_t nb, uint32_t rank, uint64_t entries, const std::string& what) {
  DBasis basis;
  basis.rank = int(rank);
  basis.entries = int(entries);
  for (uint32_t i = 0; i < rank; ++i) {
    auto row = r.vec(entries, p, str(what, "basis row ", i));
    basis.basis.insert(basis.basis.end(), row.begin(), row.end());
  }
  basis.coeffs.resize(size_t(nb) * rank);
  for (auto& v : basis.coeffs) v = r.finite((what + "basis coefficients").c_str());
  return basis;
}

// One lobe's D and G tables of every band: stored per band, or rebuilt from their bases (G
// then put in the fit's shape, as the fit did).
void read_d_g(Reader& r, FbrdfContents& c, std::vector<BandTables>& lobe, uint32_t rank, uint32_t g_rank,
              const std::string& what) {
  const FactoredModel& m = c.model;
  const uint32_t nb = uint32_t(lobe.size());
  if (rank == 0) {
    for (uint32_t b = 0; b < nb; ++b) lobe[b].D = r.vec(m.grid.d_size(), c.precision, str(what, "band ", b, " D"));
  } else {
    DBasis basis = read_basis(r, c.precision, nb, rank, m.grid.d_size(), what);
    for (uint32_t b = 0; b < nb; ++b) lobe[b].D = reconstruct_d(basis, b);
  }
  if (g_rank) {
    DBasis basis = read_basis(r, c.precision, nb, g_rank, m.grid.g_size(), what + "G ");
    for (uint32_t b = 0; b < nb; ++b) {
      lobe[b].G = reconstruct_d(basis, b);
      project_g_shape(lobe[b].G, m.grid);
    }
  }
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
  read_d_g(r, c, m.bands, rank, g_rank, "");
}

// Version 4: ρd and the clamp per band, then each lobe: its ranks, ρs, per band F (and G
// without a G basis), D, G's basis.
void read_payload_v4(Reader& r, FbrdfContents& c, uint32_t nb, uint32_t lobes) {
  FactoredModel& m = c.model;
  m.bands.resize(nb);
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_d = r.finite("rho_d");
  for (uint32_t b = 0; b < nb; ++b) {
    float v = r.get<float>("clamp");
    if (!(v > 0)) fail(r.path, ": band ", b, " clamp = ", v, " (expected > 0 or +inf)");
    m.bands[b].fr_max = v;
  }
  if (c.version >= 6) {  // the diffuse shape (its node count was checked against the file's size)
    const uint32_t nq = r.get<uint32_t>("diffuse shape nodes");
    if (nq)
      for (uint32_t b = 0; b < nb; ++b) m.bands[b].Q = r.vec(nq, c.precision, str("band ", b, " Q"));
  }
  m.extra_lobes.assign(lobes - 1, std::vector<BandTables>(nb));
  for (uint32_t k = 0; k < lobes; ++k) {
    std::vector<BandTables>& lobe = k == 0 ? m.bands : m.extra_lobes[k - 1];
    const std::string what = k == 0 ? std::string() : str("lobe ", k, " ");
    const uint32_t rank = r.get<uint32_t>("lobe D basis rank"), g_rank = r.get<uint32_t>("lobe G basis rank");
    c.lobe_ranks.push_back({int(rank), int(g_rank)});
    for (uint32_t b = 0; b < nb; ++b) lobe[b].rho_s = r.finite((what + "rho_s").c_str());
    for (uint32_t b = 0; b < nb; ++b) {
      lobe[b].F = r.vec(m.grid.f_size(), c.precision, str(what, "band ", b, " F"));
      if (!g_rank) lobe[b].G = r.vec(m.grid.g_size(), c.precision, str(what, "band ", b, " G"));
    }
    read_d_g(r, c, lobe, rank, g_rank, what);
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
  if (version <= 3) {
    rest = 4ull * nb + (version >= 2 ? 8ull : 4ull) * nb + lobe_bytes(nb, nd, ng, ntd, c.precision, rank, g_rank) + 8;
  } else {
    rest = 12ull * nb;
    if (version >= 6) {
      const uint64_t at = r.pos + rest;
      if (data.size() < at + 4)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + 4,
             " (truncated or corrupt; the diffuse shape's node count would be at byte ", at, ")");
      uint32_t nq;
      std::memcpy(&nq, data.data() + at, 4);
      if (nq != uint32_t(m.grid.g.n) && !(version >= 7 && nq == 0))
        fail(path, ": the diffuse shape has ", nq, " nodes, expected one per G elevation node (", m.grid.g.n,
             version >= 7 ? ", or 0 for none)" : ")");
      rest += 4 + (nq ? uint64_t(nb) * vec_bytes(nq, c.precision) : 0);
    }
    for (uint32_t k = 0; k < lobes; ++k) {
      const uint64_t at = r.pos + rest;
      if (data.size() < at + 8)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + 8, " (truncated or corrupt; lobe ",
             k, "'s basis ranks would be at byte ", at, ")");
      uint32_t rk, gk;
      std::memcpy(&rk, data.data() + at, 4);
      std::memcpy(&gk, data.data() + at + 4, 4);
      if (rk > nb) fail(path, ": lobe ", k, " D basis rank ", rk, " exceeds the band count ", nb);
      if (gk > nb) fail(path, ": lobe ", k, " G basis rank ", gk, " exceeds the band count ", nb);
      rest += 8 + lobe_bytes(nb, nd, ng, ntd, c.precision, rk, gk);
      if (rest > data.size()) break;  // the size check below names it
    }
    if (version >= 7 && rest <= data.size()) {
      // The residual: its rank and axes, read here (a copy of the reader at that offset) to
      // size its tables before anything is allocated.
      const uint64_t at = r.pos + rest;
      if (data.size() < at + 4 + 4 * kAxisBytes)
        fail(path, ": file is ", size, " bytes but its header implies at least ", at + 4 + 4 * kAxisBytes,
             " (truncated or corrupt; the residual's rank and axes would be at byte ", at, ")");
      Reader rr{path, data, size_t(at)};
      const uint32_t rank = rr.get<uint32_t>("residual rank");
      if (rank < 1 || int(rank) > kMaxResidualRank)
        fail(path, ": residual rank ", rank, " (expected 1..", kMaxResidualRank, ")");
      ResidualTable& res = m.residual;
      res.theta_h = get_axis(rr, "residual theta_h");
      res.phi_h = get_axis(rr, "residual phi_h");
      res.theta_d = get_axis(rr, "residual theta_d");
      res.phi_d = get_axis(rr, "residual phi_d");
      res.rank = int(rank);
      if (res.size() > (uint64_t(1) << 26))
        fail(path, ": residual grid of ", res.size(), " nodes (at most ", uint64_t(1) << 26, ")");
      rest += 4 + 4 * kAxisBytes + uint64_t(rank) * vec_bytes(res.size(), c.precision) + 4ull * rank * nb;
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
      r.pos += 4 + 4 * kAxisBytes;  // rank and axes, read above
      DBasis b = read_basis(r, c.precision, nb, uint32_t(res.rank), res.size(), "residual ");
      res.basis = std::move(b.basis);
      res.coeffs = std::move(b.coeffs);
    }
  }
  c.rank = c.lobe_ranks[0].first;
  c.g_rank = c.lobe_ranks[0].second;
  m.validate(path);
  return c;
}

}  // namespace facet::compress
