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

constexpr size_t kHeaderFixed = 8 + 4 + 4 + 4 + 4 + 4 + 6 * 16;  // version 3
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

uint64_t fbrdf_size(const FactoredModel& m, Precision p, const DBasis* basis, const std::string& summary,
                    const DBasis* g_basis) {
  uint64_t nb = m.bands.size(), nd = m.grid.d_size(), ng = m.grid.g_size();
  uint64_t n = kHeaderFixed + 4 + m.source.size() + 4 + summary.size() + 4 * nb + 12 * nb;  // wavelengths; ρd, ρs, clamp
  n += nb * vec_bytes(uint64_t(m.grid.theta_d.n), p);
  if (g_basis && g_basis->rank > 0) n += uint64_t(g_basis->rank) * vec_bytes(ng, p) + 4 * nb * g_basis->rank;
  else n += nb * vec_bytes(ng, p);
  if (basis && basis->rank > 0) n += uint64_t(basis->rank) * vec_bytes(nd, p) + 4 * nb * basis->rank;
  else n += nb * vec_bytes(nd, p);
  return n + 8;
}

void write_fbrdf(const std::string& path, const FactoredModel& m, Precision p, const DBasis* basis,
                 const std::string& summary, const DBasis* g_basis) {
  m.validate(path);
  bool use_basis = basis && basis->rank > 0;
  bool use_g_basis = g_basis && g_basis->rank > 0;
  if (use_g_basis && (g_basis->entries != int(m.grid.g_size()) ||
                      g_basis->coeffs.size() != m.bands.size() * size_t(g_basis->rank)))
    fail(path, ": G's spectral basis does not match the model's G size or band count");
  if (use_basis && (basis->entries != int(m.grid.d_size()) ||
                    basis->coeffs.size() != m.bands.size() * size_t(basis->rank)))
    fail(path, ": spectral basis does not match the model's D size or band count");
  Writer w;
  w.buf.append(kFbrdfMagic, 8);
  w.put(kFbrdfVersion);
  w.put(uint32_t(m.bands.size()));
  w.put(uint8_t(m.kind == BandKind::Rgb ? 1 : 0));
  w.put(uint8_t(m.two_sided ? 1 : 0));
  w.put(uint8_t(p));
  w.put(uint8_t(0));
  w.put(uint32_t(use_basis ? basis->rank : 0));
  w.put(uint32_t(use_g_basis ? g_basis->rank : 0));
  for (const Axis* a : {&m.grid.theta_h, &m.grid.phi_h, &m.grid.theta_d, &m.grid.phi_d, &m.grid.g, &m.grid.g_phi})
    put_axis(w, *a);
  w.bytes(m.source);
  w.bytes(summary);
  for (float l : m.wavelengths) w.put(l);
  for (const auto& t : m.bands) w.put(t.rho_d);
  for (const auto& t : m.bands) w.put(t.rho_s);
  for (const auto& t : m.bands) w.put(t.fr_max);
  for (const auto& t : m.bands) {
    w.vec(t.F, p);
    if (!use_g_basis) w.vec(t.G, p);
  }
  if (use_basis) {
    size_t ne = size_t(basis->entries);
    for (int i = 0; i < basis->rank; ++i)
      w.vec(std::vector<float>(basis->basis.begin() + i * ne, basis->basis.begin() + (i + 1) * ne), p);
    for (float c : basis->coeffs) w.put(c);
  } else {
    for (const auto& t : m.bands) w.vec(t.D, p);
  }
  if (use_g_basis) {
    size_t ne = size_t(g_basis->entries);
    for (int i = 0; i < g_basis->rank; ++i)
      w.vec(std::vector<float>(g_basis->basis.begin() + i * ne, g_basis->basis.begin() + (i + 1) * ne), p);
    for (float c : g_basis->coeffs) w.put(c);
  }
  w.put(fnv1a64(w.buf.data(), w.buf.size()));
  write_file_atomic(path, w.buf.data(), w.buf.size());
}

FbrdfContents read_fbrdf(const std::string& path) {
  std::error_code ec;
  uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, ": cannot open file (", ec.message(), ")");
  if (size > kMaxFile) fail(path, ": file is ", size, " bytes (an .fbrdf is at most ", kMaxFile, ")");
  std::vector<char> data(size);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, ": cannot open file");
    in.read(data.data(), std::streamsize(size));
    if (uint64_t(in.gcount()) != size) fail(path, ": short read");
  }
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
  uint32_t rank = r.get<uint32_t>("basis rank");
  if (rank > nb) fail(path, ": basis rank ", rank, " exceeds the band count ", nb);
  uint32_t g_rank = version >= 3 ? r.get<uint32_t>("G basis rank") : 0;
  if (g_rank > nb) fail(path, ": G basis rank ", g_rank, " exceeds the band count ", nb);
  FbrdfContents c;
  c.file_bytes = size;
  c.version = version;
  c.precision = Precision(prec);
  c.rank = int(rank);
  c.g_rank = int(g_rank);
  FactoredModel& m = c.model;
  m.kind = kind == 1 ? BandKind::Rgb : BandKind::Spectral;
  m.two_sided = two == 1;
  m.grid.theta_h = get_axis(r, "theta_h");
  m.grid.phi_h = get_axis(r, "phi_h");
  m.grid.theta_d = get_axis(r, "theta_d");
  m.grid.phi_d = get_axis(r, "phi_d");
  m.grid.g = get_axis(r, "G");
  if (version >= 3) m.grid.g_phi = get_axis(r, "G azimuth");
  validate_grid(m.grid, path);
  m.source = r.text("source description");
  c.summary = r.text("fit summary");
  // Everything that follows has a size fixed by the header: check it before allocating.
  uint64_t nd = m.grid.d_size(), ng = m.grid.g_size();
  uint64_t rest = 4ull * nb + (version >= 2 ? 12ull : 8ull) * nb + nb * vec_bytes(uint64_t(m.grid.theta_d.n), c.precision) +
                  (g_rank ? g_rank * vec_bytes(ng, c.precision) + 4ull * nb * g_rank : nb * vec_bytes(ng, c.precision)) +
                  (rank ? rank * vec_bytes(nd, c.precision) + 4ull * nb * rank : nb * vec_bytes(nd, c.precision)) + 8;
  if (uint64_t(data.size() - r.pos) != rest)
    fail(path, ": file is ", size, " bytes but its header implies ", r.pos + rest,
         " (truncated or corrupt)");
  uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (stored != fnv1a64(data.data(), data.size() - 8))
    fail(path, ": checksum mismatch (the file is corrupt)");
  m.wavelengths.resize(nb);
  for (uint32_t b = 0; b < nb; ++b) m.wavelengths[b] = r.finite("wavelengths");
  m.bands.resize(nb);
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_d = r.finite("rho_d");
  for (uint32_t b = 0; b < nb; ++b) m.bands[b].rho_s = r.finite("rho_s");
  if (version >= 2)
    for (uint32_t b = 0; b < nb; ++b) {
      float v = r.get<float>("clamp");
      if (!(v > 0)) fail(path, ": band ", b, " clamp = ", v, " (expected > 0 or +inf)");
      m.bands[b].fr_max = v;
    }
  for (uint32_t b = 0; b < nb; ++b) {
    m.bands[b].F = r.vec(size_t(m.grid.theta_d.n), c.precision, str("band ", b, " F"));
    if (!g_rank) m.bands[b].G = r.vec(m.grid.g_size(), c.precision, str("band ", b, " G"));
  }
  // A spectral basis as stored: `rank` rows of `entries`, then bands × rank coefficients.
  auto read_basis = [&](uint32_t k, uint64_t entries, const std::string& what) {
    DBasis basis;
    basis.rank = int(k);
    basis.entries = int(entries);
    for (uint32_t i = 0; i < k; ++i) {
      auto row = r.vec(entries, c.precision, str(what, "basis row ", i));
      basis.basis.insert(basis.basis.end(), row.begin(), row.end());
    }
    basis.coeffs.resize(size_t(nb) * k);
    for (auto& v : basis.coeffs) v = r.finite((what + "basis coefficients").c_str());
    return basis;
  };
  if (rank == 0) {
    for (uint32_t b = 0; b < nb; ++b) m.bands[b].D = r.vec(nd, c.precision, str("band ", b, " D"));
  } else {
    DBasis basis = read_basis(rank, nd, "");
    for (uint32_t b = 0; b < nb; ++b) m.bands[b].D = reconstruct_d(basis, b);
  }
  if (g_rank) {
    DBasis basis = read_basis(g_rank, ng, "G ");
    for (uint32_t b = 0; b < nb; ++b) {
      m.bands[b].G = reconstruct_d(basis, b);
      project_g_shape(m.bands[b].G, m.grid);
    }
  }
  m.validate(path);
  return c;
}

}  // namespace facet::compress
