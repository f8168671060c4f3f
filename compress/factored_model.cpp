// The factored microfacet model: evaluation and importance sampling (see factored_model.h).
#include "compress/factored_model.h"

#include <algorithm>
#include <cmath>

#include "brdf/angles.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "brdf/util/fast_trig.h"
#include "compress/resample.h"

namespace facet::compress {

void FactoredModel::validate(const std::string& what) const {
  validate_grid(grid, what);
  validate_bands(kind, wavelengths, what);
  if (wavelengths.size() != bands.size())
    fail(what, ": ", wavelengths.size(), " wavelengths but ", bands.size(), " band tables");
  auto check = [&](const std::vector<float>& v, size_t n, size_t b, const char* name) {
    if (v.size() != n) fail(what, ": band ", b, " table ", name, " has ", v.size(), " entries, expected ", n);
    for (size_t k = 0; k < n; ++k)
      if (!std::isfinite(v[k]) || v[k] < 0)
        fail(what, ": band ", b, " table ", name, "[", k, "] = ", v[k], " (expected finite and >= 0)");
  };
  for (size_t b = 0; b < bands.size(); ++b) {
    const auto& t = bands[b];
    if (!std::isfinite(t.rho_d) || t.rho_d < 0) fail(what, ": band ", b, " rho_d = ", t.rho_d);
    if (!std::isfinite(t.rho_s) || t.rho_s < 0) fail(what, ": band ", b, " rho_s = ", t.rho_s);
    if (!(t.fr_max > 0)) fail(what, ": band ", b, " clamp = ", t.fr_max, " (expected > 0 or +inf)");
    check(t.D, grid.d_size(), b, "D");
    check(t.F, grid.f_size(), b, "F");
    check(t.G, grid.g_size(), b, "G");
    // The diffuse shape: every band has one (on G's elevation nodes) or none does.
    check(t.Q, has_diffuse_shape() ? size_t(grid.g.n) : 0, b, "Q");
  }
  if (!residual.empty()) {
    const ResidualTable& r = residual;
    // Inside [0, π] (φh: [0, 2π]); φh and φd periodic (uniform, cell-centred), θh and θd not.
    auto axis = [&](const Axis& a, const char* name, bool circle, bool periodic) {
      const float top = circle ? 2 * kPi : kPi;
      if (a.n < 1 || a.n > 4096) fail(what, ": residual axis ", name, " has ", a.n, " nodes (expected 1..4096)");
      if (!(a.lo >= 0.f) || !(a.hi <= top + 1e-5f) || !(a.hi > a.lo))
        fail(what, ": residual axis ", name, " range [", a.lo, ", ", a.hi, "] (expected 0 <= lo < hi <= ",
             circle ? "2 pi)" : "pi)");
      if (a.periodic != periodic) fail(what, ": residual axis ", name, periodic ? " must be periodic" : " must not be periodic");
      if (a.periodic && (a.spacing != Spacing::Uniform || a.nodes != Nodes::CellCentres))
        fail(what, ": residual axis ", name, " is periodic but not uniform cell-centred");
    };
    axis(r.theta_h, "theta_h", false, false);
    axis(r.phi_h, "phi_h", true, true);
    axis(r.theta_d, "theta_d", false, false);
    axis(r.phi_d, "phi_d", false, true);
    if (r.size() > (size_t(1) << 26)) fail(what, ": residual grid of ", r.size(), " nodes (at most 2^26)");
    if (r.rank < 0 || r.rank > kMaxResidualRank) fail(what, ": residual rank ", r.rank, " (expected 0..", kMaxResidualRank, ")");
    if (r.basis.size() != size_t(r.rank) * r.size())
      fail(what, ": residual basis has ", r.basis.size(), " entries, expected ", size_t(r.rank) * r.size());
    if (r.coeffs.size() != size_t(r.rank) * bands.size())
      fail(what, ": residual coefficients: ", r.coeffs.size(), ", expected ", size_t(r.rank) * bands.size());
    for (float v : r.basis)
      if (!std::isfinite(v)) fail(what, ": residual basis entry not finite");
    for (float v : r.coeffs)
      if (!std::isfinite(v)) fail(what, ": residual coefficient not finite");
  }
  if (extra_lobes.size() + 1 > kMaxLobes) fail(what, ": ", extra_lobes.size() + 1, " lobes (at most ", kMaxLobes, ")");
  for (size_t k = 0; k < extra_lobes.size(); ++k) {
    const auto& lobe = extra_lobes[k];
    if (lobe.size() != bands.size())
      fail(what, ": lobe ", k + 1, " has ", lobe.size(), " band tables, expected ", bands.size());
    for (size_t b = 0; b < lobe.size(); ++b) {
      const auto& t = lobe[b];
      if (!std::isfinite(t.rho_s) || t.rho_s < 0) fail(what, ": lobe ", k + 1, " band ", b, " rho_s = ", t.rho_s);
      if (t.rho_d != 0) fail(what, ": lobe ", k + 1, " band ", b, " rho_d = ", t.rho_d, " (only lobe 0 has one)");
      check(t.D, grid.d_size(), b, str("D of lobe ", k + 1).c_str());
      check(t.F, grid.f_size(), b, str("F of lobe ", k + 1).c_str());
      check(t.G, grid.g_size(), b, str("G of lobe ", k + 1).c_str());
    }
  }
}

void validate_bands(BandKind kind, std::span<const float> wavelengths, const std::string& what) {
  if (wavelengths.empty()) fail(what, ": no bands");
  if (kind == BandKind::Rgb) {
    // RGB channels keep the order of the data (R, G, B: 610, 550, 465 nm nominal), which is
    // not increasing in wavelength; evaluation reads band 0 as red.
    if (wavelengths.size() != 3 || !std::equal(wavelengths.begin(), wavelengths.end(), kRgbNominal))
      fail(what, ": RGB data need the three channels R, G, B at ", kRgbNominal[0], ", ", kRgbNominal[1],
           ", ", kRgbNominal[2], " nm, got ", wavelengths.size(), " bands starting at ", wavelengths[0], " nm");
    return;
  }
  for (size_t i = 0; i < wavelengths.size(); ++i) {
    if (!std::isfinite(wavelengths[i]) || !(wavelengths[i] > 0))
      fail(what, ": wavelength ", i, " = ", wavelengths[i], " nm (expected finite and > 0)");
    if (i && !(wavelengths[i] > wavelengths[i - 1]))
      fail(what, ": spectral wavelengths must increase (band ", i, ": ", wavelengths[i], " nm after ",
           wavelengths[i - 1], " nm)");
  }
}

namespace {
// A direction below the fit's grazing limit, raised to it (same azimuth).
Vec3 raise_to_fit_domain(const Vec3& w) {
  if (w.z >= kGrazingCos) return w;
  float r = std::sqrt(w.x * w.x + w.y * w.y), s = std::sqrt(1 - kGrazingCos * kGrazingCos);
  return r > 0 ? Vec3{w.x * s / r, w.y * s / r, kGrazingCos} : Vec3{s, 0.f, kGrazingCos};
}

// theta_of (brdf/vec.h), 2·asin(|w − z|/2), with the polynomial asin.
inline float theta_poly(const Vec3& w) {
  float dx = w.x, dy = w.y, dz = w.z - 1.f;
  return 2.f * asin01_poly(0.5f * std::sqrt(dx * dx + dy * dy + dz * dz));
}
}  // namespace

bool make_lookup(const GridSpec& g, const Vec3& wi_in, const Vec3& wo_in, Lookup& l, bool need_phi_d) {
  if (!(wi_in.z > 0) || !(wo_in.z > 0)) return false;
  Vec3 wi = raise_to_fit_domain(wi_in), wo = raise_to_fit_domain(wo_in);
  // θh, φh and θd of dirs_to_half_diff without its two rotations: θd is the angle between wi
  // and h, taken by the same robust 2·asin(|wi − h|/2). (φd: the grid's φd axis has one node.)
  // The angles come from the polynomial asin and atan2 of brdf/util/fast_trig.h (a few float
  // ulps, as libm's): libm's calls were a third of the lookup's time.
  Vec3 h = normalize(wi + wo);
  if (h.x == 0 && h.y == 0 && h.z == 0) h = {0, 0, 1};
  Vec3 dh = wi - h;
  float theta_d = 2.f * asin01_poly(0.5f * std::sqrt(dot(dh, dh)));
  l.td = g.theta_d.lerp(theta_d);
  l.theta_d = theta_d;
  if (g.narrowing.empty()) {
    l.theta_hp = theta_poly(h);
  } else {
    // D's coordinate θh' (grid.h): tan θh' = tan θh / W(θd).
    const float w = g.narrowing_at(l.td);
    l.theta_hp = atan2_poly(std::sqrt(h.x * h.x + h.y * h.y), h.z * w);
  }
  l.th = g.theta_h.lerp(l.theta_hp);
  l.phi_h = atan2_poly(h.y, h.x);
  l.ph = g.phi_h.lerp(l.phi_h);
  if (g.f_phi.n > 1 || need_phi_d) {
    // φd: wi in the half vector's frame, R_y(−θh)·R_z(−φh)·wi (brdf/angles.h), from h's own
    // components (cos φh = hx / sin θh, ...); at θh = 0 the frame is the surface's.
    const float st = std::sqrt(h.x * h.x + h.y * h.y);
    const float cp = st > 1e-7f ? h.x / st : 1.f, sp = st > 1e-7f ? h.y / st : 0.f;
    const float x1 = cp * wi.x + sp * wi.y, y1 = cp * wi.y - sp * wi.x;
    l.phi_d = atan2_poly(y1, h.z * x1 - st * wi.z);
    if (g.f_phi.n > 1) l.fpd = g.f_phi.lerp(l.phi_d);
  }
  l.gi = g.g.lerp(theta_poly(wi));
  l.go = g.g.lerp(theta_poly(wo));
  if (g.g_phi.n > 1) {
    l.gpi = g.g_phi.lerp(atan2_poly(wi.y, wi.x));
    l.gpo = g.g_phi.lerp(atan2_poly(wo.y, wo.x));
  }
  l.inv_cc = 1.f / (std::max(wi.z, 1e-6f) * std::max(wo.z, 1e-6f));
  return true;
}

void residual_corners(const ResidualTable& r, const Lookup& l, uint32_t idx[16], float w[16]) {
  const Lerp a = r.theta_h.lerp(l.theta_hp), b = r.phi_h.lerp(l.phi_h), c = r.theta_d.lerp(l.theta_d),
             d = r.phi_d.lerp(l.phi_d);
  const uint32_t nb = uint32_t(r.phi_h.n), nc = uint32_t(r.theta_d.n), nd = uint32_t(r.phi_d.n);
  int k = 0;
  for (int ia = 0; ia < 2; ++ia)
    for (int ib = 0; ib < 2; ++ib)
      for (int ic = 0; ic < 2; ++ic)
        for (int id = 0; id < 2; ++id, ++k) {
          idx[k] = ((uint32_t(ia ? a.i1 : a.i0) * nb + uint32_t(ib ? b.i1 : b.i0)) * nc + uint32_t(ic ? c.i1 : c.i0)) * nd +
                   uint32_t(id ? d.i1 : d.i0);
          w[k] = (ia ? a.t : 1 - a.t) * (ib ? b.t : 1 - b.t) * (ic ? c.t : 1 - c.t) * (id ? d.t : 1 - d.t);
        }
}

void residual_rows(const ResidualTable& r, const Lookup& l, float* rows) {
  uint32_t idx[16];
  float w[16];
  residual_corners(r, l, idx, w);
  const size_t ne = r.size();
  for (int j = 0; j < r.rank; ++j) {
    const float* row = r.basis.data() + size_t(j) * ne;
    float s = 0;
    for (int q = 0; q < 16; ++q) s += w[q] * row[idx[q]];
    rows[j] = s;
  }
}

ResidualTable residual_axes(const GridSpec& g, int nth, int nph, int ntd, int npd) {
  ResidualTable r;
  r.theta_h = {nth, 0.f, kPi / 2, Spacing::Sqrt, Nodes::CellCentres, false};
  r.phi_h = {g.phi_h.n > 1 ? nph : 1, g.phi_h.lo, g.phi_h.hi, Spacing::Uniform, Nodes::CellCentres, true};
  r.theta_d = {ntd, 0.f, kPi / 2, Spacing::Uniform, Nodes::CellCentres, false};
  r.phi_d = {npd, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  return r;
}

namespace {
inline float lerp1(const std::vector<float>& t, const Lerp& l) {
  return (1 - l.t) * t[l.i0] + l.t * t[l.i1];
}
inline float lerp_d(const std::vector<float>& D, int nphi, const Lerp& th, const Lerp& ph) {
  float a = (1 - ph.t) * D[th.i0 * nphi + ph.i0] + ph.t * D[th.i0 * nphi + ph.i1];
  float b = (1 - ph.t) * D[th.i1 * nphi + ph.i0] + ph.t * D[th.i1 * nphi + ph.i1];
  return (1 - th.t) * a + th.t * b;
}

// One lobe's ρs·D·F·G·G/(cos cos) of one band, inline: FactoredBrdf::eval calls it for eight
// bands per evaluation and every lobe.
// ρd·Q(θi)·Q(θo) (ρd without a diffuse shape); Q lies on G's elevation nodes.
inline float eval_diffuse(const BandTables& t, const Lookup& l) {
  return t.Q.empty() ? t.rho_d : t.rho_d * lerp1(t.Q, l.gi) * lerp1(t.Q, l.go);
}

inline float eval_lobe(const BandTables& t, const GridSpec& g, const Lookup& l) {
  const int np = g.g_phi.n;
  const float gg = np == 1 ? lerp1(t.G, l.gi) * lerp1(t.G, l.go)
                           : lerp_d(t.G, np, l.gi, l.gpi) * lerp_d(t.G, np, l.go, l.gpo);
  const float f = g.f_phi.n == 1 ? lerp1(t.F, l.td) : lerp_d(t.F, g.f_phi.n, l.td, l.fpd);
  return t.rho_s * lerp_d(t.D, g.phi_h.n, l.th, l.ph) * f * gg * l.inv_cc;
}
}  // namespace

float eval_tables(const BandTables& t, const GridSpec& g, const Lookup& l) {
  return std::min(eval_diffuse(t, l) + eval_lobe(t, g, l), t.fr_max);
}

float eval_d(const std::vector<float>& D, const GridSpec& g, float theta_h, float phi_h) {
  return lerp_d(D, g.phi_h.n, g.theta_h.lerp(theta_h), g.phi_h.lerp(phi_h));
}

template <class T>
void project_g_shape(std::vector<T>& G, const GridSpec& grid, const std::vector<uint8_t>* has_data) {
  const int ng = grid.g.n, np = grid.g_phi.n;
  if (G.size() != grid.g_size()) fail("G table has ", G.size(), " entries, expected ", grid.g_size());
  if (has_data && has_data->size() != G.size())
    fail("G data flags: ", has_data->size(), " for ", G.size(), " nodes");
  double pole = 0;
  for (int m = 0; m < np; ++m) pole += double(G[m]);
  for (int m = 0; m < np; ++m) G[m] = T(std::max(0.0, pole / np));
  for (int k = 1; k < ng - 1; ++k) {
    const double c = std::max(0.0, std::cos(grid.g.node(k))) / std::max(1e-12, std::cos(grid.g.node(k - 1)));
    for (int m = 0; m < np; ++m) {
      const size_t i = size_t(k) * np + m;
      if (has_data && !(*has_data)[i]) G[i] = T(G[i - np] * c);  // no data: G/cos held
      G[i] = std::clamp(G[i], T(G[i - np] * c * c), G[i - np]);
    }
  }
  for (int m = 0; m < np; ++m) G[size_t(ng - 1) * np + m] = T(0);
}
template void project_g_shape(std::vector<float>&, const GridSpec&, const std::vector<uint8_t>*);
template void project_g_shape(std::vector<double>&, const GridSpec&, const std::vector<uint8_t>*);

double d_cos_integral(const std::vector<double>& D, const GridSpec& g) {
  // The D table covers one period P = hi − lo of φh (validate_grid: P = π/k); the full circle
  // sees each φh cell 2π/P times. (Until this was 2P/π, right only for P = π.) Along φh the
  // cell sum is exact for the periodic interpolant of uniform nodes, along θh a midpoint rule.
  double full = 2.0 * kPiD / (double(g.phi_h.hi) - g.phi_h.lo);
  double sum = 0;
  for (int i = 0; i < g.theta_h.n; ++i) {
    double a, b;
    g.theta_h.cell_edges(i, a, b);
    double band = 0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a));  // ∫cos sin dθ
    for (int j = 0; j < g.phi_h.n; ++j)
      sum += D[size_t(i) * g.phi_h.n + j] * band * g.phi_h.cell_width(j) * full;
  }
  return sum;
}

FactoredBrdf::FactoredBrdf(FactoredModel model) : model_(std::move(model)) {
  model_.validate("factored model");
  if (model_.kind == BandKind::Spectral) band_index_ = IntervalIndex(model_.wavelengths);
  build_sampler();
}

std::string FactoredBrdf::describe() const {
  return str("factored microfacet model, ", model_.bands.size(), " bands ",
             model_.wavelengths.front(), "-", model_.wavelengths.back(), " nm, grid ",
             model_.grid.theta_h.n, "x", model_.grid.phi_h.n, "x", model_.grid.theta_d.n, "x",
             model_.grid.phi_d.n, model_.lobes() > 1 ? str(", ", model_.lobes(), " lobes") : std::string(),
             model_.residual.empty() ? std::string()
                                     : str(", residual ", model_.residual.theta_h.n, "x", model_.residual.phi_h.n, "x",
                                           model_.residual.theta_d.n, "x", model_.residual.phi_d.n, " rank ",
                                           model_.residual.rank),
             (model_.source.empty() ? "" : ": "), model_.source);
}

std::vector<float> FactoredBrdf::retro_table() const {
  // Retro-reflection, fr(h, h)·cos²θh = Σ_k ρs_k·D_k(h)·F_k(0)·G_k(h)² (Dupuy et al. 2015
  // estimate an NDF from it): the lobes' D seen through their own G, which is 0 at the horizon,
  // where D itself is fitted by grazing data alone and is no distribution of normals. Summed in
  // double, lobe 0's bands first, then each further lobe's (sdk/fbrdf.h sums in this order).
  const GridSpec& g = model_.grid;
  const size_t nb = model_.bands.size();
  std::vector<double> d(g.d_size(), 0.0);
  auto add_lobe = [&](const BandTables& t) {
    const float f0 = t.F[0];  // θd = 0 (and F's first φd node)
    for (int i = 0; i < g.theta_h.n; ++i)
      for (int j = 0; j < g.phi_h.n; ++j) {
        const float gh = lerp_d(t.G, g.g_phi.n, g.g.lerp(float(g.theta_h.node(i))),
                                g.g_phi.lerp(float(g.phi_h.node(j))));
        d[size_t(i) * g.phi_h.n + j] += double(t.rho_s) * t.D[size_t(i) * g.phi_h.n + j] * f0 * gh * gh / double(nb);
      }
  };
  for (const auto& t : model_.bands) add_lobe(t);
  for (const auto& lobe : model_.extra_lobes)
    for (const auto& t : lobe) add_lobe(t);
  return std::vector<float>(d.begin(), d.end());
}

size_t FactoredBrdf::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.size() * sizeof(v[0]); };
  auto tables = [&](const BandTables& t) { return sizeof(BandTables) + bytes(t.D) + bytes(t.F) + bytes(t.G) + bytes(t.Q); };
  size_t b = bytes(model_.wavelengths) + bytes(model_.residual.basis) + bytes(model_.residual.coeffs);
  for (const BandTables& t : model_.bands) b += tables(t);
  for (const auto& lobe : model_.extra_lobes)
    for (const BandTables& t : lobe) b += tables(t);
  return b + bytes(theta_edges_) + bytes(cell_pdf_) + bytes(cdf_) + bytes(sin2_edges_) + bytes(row_scale_) +
         bytes(col_cos_) + bytes(col_sin_) + bytes(ndf_);
}

std::optional<float> FactoredBrdf::ndf(const Vec3& h) const {
  if (!(h.z > 0.f)) return 0.f;
  // The lobes' distribution mixed with the diffuse term's, a constant 1/π (∫ cos θh / π = 1),
  // by the sampler's weights: an acquisition placed by the lobes alone would hold no node (and
  // read 0) where the lobes' D is 0 but ρd is not.
  // With narrowing, D's coordinate at retro-reflection (θd = 0): tan θh' = tan θh / W(0).
  const float w0 = model_.grid.narrowing_at(Lerp{});  // θd = 0: the first node's
  const float th = w0 == 1.f ? std::acos(std::min(1.f, h.z)) : std::atan2(std::sqrt(h.x * h.x + h.y * h.y), h.z * w0);
  const float d = eval_d(ndf_, model_.grid, th, std::atan2(h.y, h.x));
  return (1.f - w_diffuse_) * d + w_diffuse_ * kInvPi;
}

bool FactoredBrdf::to_upper(Vec3& wi, Vec3& wo) const {
  if (model_.two_sided && wi.z < 0) {
    wi.z = -wi.z;
    wo.z = -wo.z;
  }
  return wi.z > 0 && wo.z > 0;
}

bool FactoredBrdf::lookup(const Vec3& wi_in, const Vec3& wo_in, Lookup& l, float* rrows) const {
  Vec3 wi = wi_in, wo = wo_in;
  const bool residual = !model_.residual.empty();
  if (!to_upper(wi, wo) || !make_lookup(model_.grid, wi, wo, l, residual)) return false;
  if (residual) residual_rows(model_.residual, l, rrows);
  return true;
}

void FactoredBrdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  Lookup l;
  float rrows[kMaxResidualRank];
  if (!lookup(wi, wo, l, rrows)) {
    std::fill(out.begin(), out.end(), 0.f);
    return;
  }
  size_t n = std::min(out.size(), model_.bands.size());
  for (size_t b = 0; b < n; ++b) out[b] = eval_band(b, l, rrows);
}

float FactoredBrdf::eval_band(size_t b, const Lookup& l, const float* rrows) const {
  const BandTables& t = model_.bands[b];
  float v = eval_diffuse(t, l) + eval_lobe(t, model_.grid, l);
  for (const auto& lobe : model_.extra_lobes) v += eval_lobe(lobe[b], model_.grid, l);
  if (!model_.residual.empty()) v *= std::exp(residual_log(model_.residual, b, rrows));
  return std::min(v, t.fr_max);
}

void FactoredBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                        std::span<float> out) const {
  Lookup l;
  float rrows[kMaxResidualRank];
  if (!lookup(wi, wo, l, rrows)) {
    std::fill(out.begin(), out.end(), 0.f);
    return;
  }
  auto band = [&](int b) { return eval_band(size_t(b), l, rrows); };
  if (model_.kind == BandKind::Rgb && model_.bands.size() == 3) {
    float c[3] = {band(0), band(1), band(2)};
    for (size_t k = 0; k < lambda.size(); ++k) {
      float w[3];
      rgb_basis(lambda[k], w);
      out[k] = w[0] * c[0] + w[1] * c[1] + w[2] * c[2];
    }
    return;
  }
  int last0 = -1, last1 = -1;
  float v0 = 0, v1 = 0;
  for (size_t k = 0; k < lambda.size(); ++k) {
    BandLerp bl = band_lerp(model_.wavelengths, lambda[k], band_index_);
    if (bl.i0 != last0) v0 = bl.i0 == last1 ? v1 : band(bl.i0);
    last0 = bl.i0;
    v1 = bl.i1 == bl.i0 ? v0 : band(bl.i1);
    last1 = bl.i1;
    out[k] = (1 - bl.t) * v0 + bl.t * v1;
  }
}

namespace {
// Q(0)·2∫ Q(θ) cos θ sin θ dθ: the diffuse shape's factor in the diffuse term's normal-incidence
// albedo (1 without a shape); the midpoint rule on 256 steps of the interpolated table.
double diffuse_shape_albedo(const std::vector<float>& Q, const GridSpec& g) {
  if (Q.empty()) return 1.0;
  constexpr int n = 256;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double th = (i + 0.5) * (kPiD / 2) / n;
    sum += lerp1(Q, g.g.lerp(float(th))) * std::cos(th) * std::sin(th);
  }
  return lerp1(Q, g.g.lerp(0.f)) * 2 * sum * (kPiD / 2) / n;
}
}  // namespace

void FactoredBrdf::build_sampler() {
  const GridSpec& g = model_.grid;
  size_t nb = model_.bands.size();
  // The two terms' normal-incidence albedos.
  double a_d = 0, a_s = 0;
  auto add_lobe = [&](const BandTables& t) {
    std::vector<double> dd(t.D.begin(), t.D.end());
    a_s += 4.0 * t.rho_s * d_cos_integral(dd, g) * t.F[0] * t.G[0] * t.G[0] / double(nb);
  };
  for (const auto& t : model_.bands) {
    add_lobe(t);
    a_d += kPiD * t.rho_d * diffuse_shape_albedo(t.Q, g) / double(nb);
  }
  for (const auto& lobe : model_.extra_lobes)
    for (const auto& t : lobe) add_lobe(t);
  // Half vectors are drawn from the lobes' retro-reflection, not from D alone: a fitted D can
  // hold mass near the horizon that G cancels (grazing data alone fit it there), and half
  // vectors drawn from it reflect below the horizon (measured: a third of the samples on the
  // main job's Morpho fit at every θi; 2 % at normal incidence from the retro-reflection).
  const std::vector<float> retro = retro_table();
  const double retro_norm = d_cos_integral(std::vector<double>(retro.begin(), retro.end()), g);
  ndf_.assign(retro.size(), 0.f);
  if (retro_norm > 0)
    for (size_t k = 0; k < retro.size(); ++k) ndf_[k] = float(retro[k] / retro_norm);
  // Cell edges in θ: the D axis's cells halved, closed to [0, π/2].
  theta_edges_.clear();
  if (g.theta_h.lo > 0) theta_edges_.push_back(0.0);
  for (int i = 0; i < g.theta_h.n; ++i) {
    double a, b;
    g.theta_h.cell_edges(i, a, b);
    if (theta_edges_.empty() || theta_edges_.back() < a) theta_edges_.push_back(a);
    theta_edges_.push_back(g.theta_h.to_x((2 * i + 1) / (2.0 * g.theta_h.n)));
    theta_edges_.push_back(b);
  }
  if (theta_edges_.back() < kPiD / 2 - 1e-9) theta_edges_.push_back(kPiD / 2);
  theta_edges_.back() = std::min(theta_edges_.back(), kPiD / 2);
  nt_ = int(theta_edges_.size()) - 1;
  np_ = std::max(32, 4 * g.phi_h.n);
  double dphi = 2 * kPiD / np_;
  cell_pdf_.assign(size_t(nt_) * np_, 0.f);
  std::vector<double> w(cell_pdf_.size());
  double total = 0;
  for (int i = 0; i < nt_; ++i) {
    double a = theta_edges_[i], b = theta_edges_[i + 1];
    double band = 0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a));
    for (int j = 0; j < np_; ++j) {
      double p0 = j * dphi, p1 = (j + 1) * dphi;
      float m = 0;
      for (double tt : {a, b, 0.5 * (a + b)})
        for (double pp : {p0, p1, 0.5 * (p0 + p1)}) m = std::max(m, eval_d(retro, g, float(tt), float(pp)));
      w[size_t(i) * np_ + j] = double(m) * band * dphi;
      total += w[size_t(i) * np_ + j];
    }
  }
  // The tables sample() and pdf_h() read instead of trigonometry: sin² of the row edges, each
  // row's 1 / (∫ cos θ sin θ dθ · Δφ), and the column edges' directions.
  sin2_edges_.resize(theta_edges_.size());
  for (size_t i = 0; i < theta_edges_.size(); ++i) sin2_edges_[i] = float(std::sin(theta_edges_[i]) * std::sin(theta_edges_[i]));
  sin2_edges_.front() = std::max(0.f, sin2_edges_.front());
  row_scale_.assign(size_t(nt_), 0.f);
  for (int i = 0; i < nt_; ++i) {
    double band = 0.5 * (double(sin2_edges_[i + 1]) - double(sin2_edges_[i]));
    row_scale_[i] = band > 0 ? float(1.0 / (band * dphi)) : 0.f;
  }
  col_cos_.resize(size_t(np_) + 1);
  col_sin_.resize(size_t(np_) + 1);
  for (int j = 0; j <= np_; ++j) {
    col_cos_[j] = float(std::cos(j * dphi));
    col_sin_[j] = float(std::sin(j * dphi));
  }
  row_index_ = IntervalIndex(sin2_edges_);
  cdf_.assign(cell_pdf_.size(), 1.f);
  if (!(total > 0) || !std::isfinite(total)) {
    w_diffuse_ = 1.f;  // no specular term: cosine sampling only
    return;
  }
  double acc = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    cell_pdf_[k] = float(w[k] / total);
    acc += w[k] / total;
    cdf_[k] = float(acc);
  }
  cdf_.back() = 1.f;
  // The cell a uniform x falls in, in O(1): with 0 put before the CDF, the interval holding x
  // is the first cell whose CDF exceeds x (std::upper_bound's answer, exactly).
  std::vector<float> with_zero(cdf_.size() + 1, 0.f);
  std::copy(cdf_.begin(), cdf_.end(), with_zero.begin() + 1);
  cell_index_ = IntervalIndex(with_zero);
  double wd = a_d + a_s > 0 ? a_d / (a_d + a_s) : 0.5;
  w_diffuse_ = float(std::clamp(wd, 0.05, 0.95));
}

int FactoredBrdf::phi_cell(const Vec3& h) const {
  float phi = atan2_poly(h.y, h.x);
  if (!(phi == phi)) return 0;  // a NaN direction: any column (the float → int cast would be UB)
  phi += float(phi < 0) * (2 * kPi);
  int j = std::clamp(int(phi * (float(np_) / (2 * kPi))), 0, np_ - 1);
  // Settle the column against the edge directions the sampler draws between (rounding of
  // atan2 near an edge): h before edge j has a negative cross product with it.
  auto side = [&](int e) { return col_cos_[e] * h.y - col_sin_[e] * h.x; };
  if (j > 0 && side(j) < 0) --j;
  else if (j + 1 < np_ && side(j + 1) >= 0) ++j;
  return j;
}

float FactoredBrdf::pdf_h(const Vec3& h) const {
  if (!(h.z > 0) || w_diffuse_ >= 1.f) return 0.f;
  // The θ row from sin²θ (increasing on [0, π/2]) against the rows' sin² edges: no asin.
  float s2 = h.x * h.x + h.y * h.y;
  int i = std::clamp(int(row_index_.interval(s2)), 0, nt_ - 1);
  return cell_pdf_[size_t(i) * np_ + phi_cell(h)] * h.z * row_scale_[i];
}

BrdfSample FactoredBrdf::sample(const Vec3& wi_in, Vec2 u) const {
  Vec3 wi = wi_in;
  bool flip = model_.two_sided && wi.z < 0;
  if (flip) wi.z = -wi.z;
  if (!(wi.z > 0)) return {};
  Vec3 wo;
  if (u.x < w_diffuse_) {
    u.x = std::min(u.x / w_diffuse_, 0.99999994f);
    wo = sample_cosine_hemisphere(u);
  } else {
    float x = std::min((u.x - w_diffuse_) / (1 - w_diffuse_), 0.99999994f);
    size_t k = std::min(size_t(cell_index_.interval(x)), cdf_.size() - 1);
    while (k > 0 && cell_pdf_[k] == 0) --k;  // never land on an empty cell
    float lo = k ? cdf_[k - 1] : 0.f;
    float r = cell_pdf_[k] > 0 ? std::clamp((x - lo) / cell_pdf_[k], 0.f, 1.f) : 0.5f;
    int i = int(k / size_t(np_)), j = int(k % size_t(np_));
    // sin²θ uniform between the row's edges, φ uniform across the column.
    float sa = sin2_edges_[i], sb = sin2_edges_[i + 1];
    float s2 = std::clamp(sa + r * (sb - sa), sa, sb);
    float st = std::sqrt(s2), ct = std::sqrt(std::max(0.f, 1.f - s2));
    float delta = u.y * (2 * kPi / float(np_)), sd, cd;  // ≤ 2π/32 < π/4 (np_ ≥ 32)
    sincos_quarter(delta, sd, cd);
    float cp = col_cos_[j] * cd - col_sin_[j] * sd, sp = col_sin_[j] * cd + col_cos_[j] * sd;
    Vec3 h{st * cp, st * sp, ct};
    const float ws = sampling_narrowing(wi);
    if (ws != 1.f) h = normalize(Vec3{h.x, h.y, h.z / ws});  // h' → h: tan θh = W tan θh'
    if (!(dot(wi, h) > 0)) return {};
    wo = normalize(reflect(wi, h));
  }
  if (!(wo.z > 0)) return {};
  float p = pdf(wi, wo);
  if (!(p > 0)) return {};
  if (flip) wo.z = -wo.z;
  return {wo, p};
}

float FactoredBrdf::pdf(const Vec3& wi_in, const Vec3& wo_in) const {
  Vec3 wi = wi_in, wo = wo_in;
  if (!to_upper(wi, wo)) return 0.f;
  float p = w_diffuse_ * cosine_hemisphere_pdf(wo.z);
  if (w_diffuse_ < 1.f) {
    Vec3 h = normalize(wi + wo);
    float c = dot(wi, h);
    if (c > 0) {
      const float ws = sampling_narrowing(wi);
      float ph;
      if (ws == 1.f) {
        ph = pdf_h(h);
      } else {
        // The table's density at h' (tan θh' = tan θh / W) times dω'/dω = cos³θh' / (W² cos³θh).
        const Vec3 hp = normalize(Vec3{h.x, h.y, h.z * ws});
        const float r = hp.z / (ws * h.z);
        ph = pdf_h(hp) * r * r * r * ws;
      }
      p += (1 - w_diffuse_) * ph / (4 * c);
    }
  }
  return p;
}

float FactoredBrdf::sampling_narrowing(const Vec3& wi) const {
  if (model_.grid.narrowing.empty()) return 1.f;
  // The mirror configuration's: θd = θi where h is the normal.
  return model_.grid.narrowing_at(model_.grid.theta_d.lerp(std::acos(std::clamp(wi.z, 0.f, 1.f))));
}

}  // namespace facet::compress
