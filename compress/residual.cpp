// The residual fit (see residual.h).
#include "compress/residual.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "brdf/util/error.h"
#include "compress/spectral_basis.h"

namespace facet::compress {

std::string ResidualSpec::describe() const {
  return enabled() ? str("residual ", theta_h, "x", phi_h, "x", theta_d, "x", phi_d, " rank <= ", max_rank, " tol ",
                         rank_tol, " floor ", floor, " lambda ", lambda)
                   : std::string("no residual");
}

namespace {

// The samples' corners on the residual grid (shared by every band).
struct Corners {
  std::vector<uint32_t> idx;  ///< 16 per sample
  std::vector<float> w;
};

// The residual grid's neighbours along each axis (the φ axes wrap): the smoothing term's graph.
struct Neighbours {
  int n[4] = {1, 1, 1, 1};
  bool periodic[4] = {false, false, false, false};
  size_t stride[4] = {0, 0, 0, 0};
  explicit Neighbours(const ResidualTable& t) {
    const Axis* a[4] = {&t.theta_h, &t.phi_h, &t.theta_d, &t.phi_d};
    for (int k = 0; k < 4; ++k) n[k] = a[k]->n, periodic[k] = a[k]->periodic;
    stride[3] = 1;
    for (int k = 2; k >= 0; --k) stride[k] = stride[k + 1] * size_t(n[k + 1]);
  }
  // Calls f(m) for each neighbour m of node e.
  template <class F>
  void each(size_t e, F&& f) const {
    for (int k = 0; k < 4; ++k) {
      if (n[k] < 2) continue;
      const int i = int((e / stride[k]) % size_t(n[k]));
      if (i > 0) f(e - stride[k]);
      else if (periodic[k]) f(e + stride[k] * size_t(n[k] - 1));
      if (i + 1 < n[k]) f(e + stride[k]);
      else if (periodic[k]) f(e - stride[k] * size_t(n[k] - 1));
    }
  }
  double degree(size_t e) const {
    double d = 0;
    each(e, [&](size_t) { d += 1; });
    return d;
  }
};

// y = (Kᵀ W K + ridge·I + smooth·L) x over the samples of one band (L: the grid's graph Laplacian).
void apply_normal(const Corners& k, const Neighbours& nb, const std::vector<float>& ws, double ridge, double smooth,
                  const std::vector<double>& x, std::vector<double>& y) {
  for (size_t e = 0; e < y.size(); ++e) {
    double lap = 0;
    nb.each(e, [&](size_t m) { lap += x[e] - x[m]; });
    y[e] = ridge * x[e] + smooth * lap;
  }
  const size_t ns = ws.size();
  for (size_t s = 0; s < ns; ++s) {
    if (ws[s] == 0.f) continue;
    const uint32_t* id = &k.idx[16 * s];
    const float* w = &k.w[16 * s];
    double v = 0;
    for (int q = 0; q < 16; ++q) v += double(w[q]) * x[id[q]];
    v *= ws[s];
    for (int q = 0; q < 16; ++q) y[id[q]] += v * w[q];
  }
}

// One band's residual table by preconditioned conjugate gradients from x (warm start).
void solve_band(const Corners& k, const Neighbours& nbr, const std::vector<float>& ws, const std::vector<float>& ts,
                double lambda, std::vector<double>& x) {
  const size_t ne = x.size(), ns = ws.size();
  std::vector<double> diag(ne, 0.0), rhs(ne, 0.0);
  for (size_t s = 0; s < ns; ++s) {
    if (ws[s] == 0.f) continue;
    for (int q = 0; q < 16; ++q) {
      const double w = k.w[16 * s + q];
      diag[k.idx[16 * s + q]] += ws[s] * w * w;
      rhs[k.idx[16 * s + q]] += ws[s] * w * ts[s];
    }
  }
  double mean = 0;
  size_t touched = 0;
  for (double d : diag)
    if (d > 0) mean += d, ++touched;
  if (touched == 0) {
    std::fill(x.begin(), x.end(), 0.0);
    return;
  }
  mean /= double(touched);
  const double smooth = lambda * mean, ridge = 1e-6 * mean;
  for (size_t e = 0; e < ne; ++e) diag[e] += ridge + smooth * nbr.degree(e);
  std::vector<double> r(ne), z(ne), p(ne), ap(ne);
  apply_normal(k, nbr, ws, ridge, smooth, x, ap);
  double rhs_norm = 0;
  for (size_t n = 0; n < ne; ++n) {
    r[n] = rhs[n] - ap[n];
    rhs_norm += rhs[n] * rhs[n];
  }
  auto precondition = [&] {
    for (size_t n = 0; n < ne; ++n) z[n] = r[n] / diag[n];
  };
  precondition();
  p = z;
  double rz = 0;
  for (size_t n = 0; n < ne; ++n) rz += r[n] * z[n];
  for (int it = 0; it < 100; ++it) {
    double rr = 0;
    for (size_t n = 0; n < ne; ++n) rr += r[n] * r[n];
    if (rr <= 1e-10 * rhs_norm) break;
    apply_normal(k, nbr, ws, ridge, smooth, p, ap);
    double pap = 0;
    for (size_t n = 0; n < ne; ++n) pap += p[n] * ap[n];
    if (!(pap > 0)) break;
    const double alpha = rz / pap;
    for (size_t n = 0; n < ne; ++n) {
      x[n] += alpha * p[n];
      r[n] -= alpha * ap[n];
    }
    precondition();
    double rz1 = 0;
    for (size_t n = 0; n < ne; ++n) rz1 += r[n] * z[n];
    const double beta = rz1 / rz;
    rz = rz1;
    for (size_t n = 0; n < ne; ++n) p[n] = z[n] + beta * p[n];
  }
}

// The log-ratio targets and weights of one band (residual.h).
void band_targets(const Resampled& data, const std::vector<float>& model, size_t b, double floor,
                  std::vector<float>& ws, std::vector<float>& ts) {
  const SampleSet& s = data.samples;
  const size_t ns = s.size(), nb = data.wavelengths.size();
  const float* d = data.band(b);
  std::vector<float> dc;
  for (size_t j = 0; j < ns; ++j)
    if (d[j] > 0) dc.push_back(d[j] / s.inv_cc[j]);
  ws.assign(ns, 0.f);
  ts.assign(ns, 0.f);
  if (dc.empty()) return;
  std::nth_element(dc.begin(), dc.begin() + long(dc.size() / 2), dc.end());
  const double eps = std::max(1e-30, floor * double(dc[dc.size() / 2]));
  for (size_t j = 0; j < ns; ++j) {
    if (!(d[j] >= 0)) continue;  // masked (NaN)
    const double c = 1.0 / s.inv_cc[j], xd = d[j] * c, xm = double(model[j * nb + b]) * c;
    const double t = std::log((xd + eps) / (xm + eps));
    const double f = xd / (xd + eps);
    ws[j] = float(s.wvi[j] * f * f);
    ts[j] = float(std::clamp(t, -0.9 * kMaxLogResidual, 0.9 * kMaxLogResidual));
  }
}

}  // namespace

ResidualFit fit_residual(const FactoredBrdf& model, const Resampled& data, const ResidualSpec& spec, bool half,
                         bool half_coefficients) {
  auto t0 = std::chrono::steady_clock::now();
  const FactoredModel& m = model.model();
  if (!m.residual.empty()) fail("fit_residual: the model already has a residual");
  if (spec.theta_h < 1 || spec.phi_h < 1 || spec.theta_d < 1 || spec.phi_d < 1)
    fail("fit_residual: residual grid ", spec.theta_h, "x", spec.phi_h, "x", spec.theta_d, "x", spec.phi_d);
  ResidualFit out;
  ResidualTable table = residual_axes(m.grid, spec.theta_h, spec.phi_h, spec.theta_d, spec.phi_d);
  const SampleSet& s = data.samples;
  const size_t ns = s.size(), nb = m.bands.size(), ne = table.size();
  if (data.wavelengths.size() != nb) fail("fit_residual: ", data.wavelengths.size(), " data bands for a model of ", nb);
  // The corners of every sample, and the model's value there (every band).
  Corners k;
  k.idx.assign(16 * ns, 0);
  k.w.assign(16 * ns, 0.f);
  std::vector<float> mv(ns * nb, 0.f);
  tbb::parallel_for(size_t(0), ns, [&](size_t j) {
    Lookup l;
    if (make_lookup(m.grid, s.wi[j], s.wo[j], l, true)) residual_corners(table, l, &k.idx[16 * j], &k.w[16 * j]);
    model.eval_bands(s.wi[j], s.wo[j], std::span<float>(&mv[j * nb], nb));
  });
  // Per band, in two chains of neighbouring bands (each warm-starts from the band before it).
  std::vector<std::vector<float>> tables(nb);
  std::vector<double> e_before(nb, 0.0), e_after(nb, 0.0);
  const Neighbours neighbours(table);
  const size_t chains = std::min<size_t>(nb, 4);
  tbb::parallel_for(size_t(0), chains, [&](size_t c) {
    const size_t b0 = c * nb / chains, b1 = (c + 1) * nb / chains;
    std::vector<double> x(ne, 0.0);
    std::vector<float> ws, ts;
    for (size_t b = b0; b < b1; ++b) {
      band_targets(data, mv, b, spec.floor, ws, ts);
      solve_band(k, neighbours, ws, ts, spec.lambda, x);
      for (auto& v : x) v = std::clamp(v, -0.9 * double(kMaxLogResidual), 0.9 * double(kMaxLogResidual));
      tables[b].assign(x.begin(), x.end());
      for (size_t j = 0; j < ns; ++j) {
        if (ws[j] == 0.f) continue;
        double r = 0;
        for (int q = 0; q < 16; ++q) r += double(k.w[16 * j + q]) * x[k.idx[16 * j + q]];
        e_before[b] += double(ws[j]) * ts[j] * ts[j];
        e_after[b] += double(ws[j]) * (r - ts[j]) * (r - ts[j]);
      }
    }
  });
  for (size_t b = 0; b < nb; ++b) out.e_before += e_before[b], out.e_after += e_after[b];
  DBasis basis = fit_table_basis(tables, std::min(spec.max_rank, kMaxResidualRank), spec.rank_tol, half, true, half_coefficients);
  table.rank = basis.rank;
  table.basis = std::move(basis.basis);
  table.coeffs = std::move(basis.coeffs);
  out.max_basis_residual = basis.max_residual;
  out.table = std::move(table);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace facet::compress
