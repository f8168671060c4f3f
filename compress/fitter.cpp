// Alternating weighted least squares fit of the factored model (see fitter.h).
#include "compress/fitter.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "brdf/util/error.h"
#include "brdf/util/progress.h"

namespace facet::compress {

namespace {

using Clock = std::chrono::steady_clock;

// The G nodes of sample j's incoming (out = false) or outgoing direction and their bilinear
// weights in (θ, φ), table [θ node][φ node]; entries of weight 0 are dropped (with one φ node
// this is the plain linear interpolation in θ, term for term). Returns how many.
inline int g_nodes(const SampleSet& s, size_t j, bool out, int idx[4], double wt[4]) {
  const int np = s.grid.g_phi.n;
  const int k0 = out ? s.go0[j] : s.gi0[j];
  const double t = out ? s.gto[j] : s.gti[j];
  const int m0 = out ? s.gpo0[j] : s.gpi0[j], m1 = out ? s.gpo1[j] : s.gpi1[j];
  const double u = out ? s.gpto[j] : s.gpti[j];
  const int cand[4] = {k0 * np + m0, k0 * np + m1, (k0 + 1) * np + m0, (k0 + 1) * np + m1};
  const double cw[4] = {(1 - t) * (1 - u), (1 - t) * u, t * (1 - u), t * u};
  int n = 0;
  for (int p = 0; p < 4; ++p)
    if (cw[p] != 0 || p == 0) {
      idx[n] = cand[p];
      wt[n++] = cw[p];
    }
  return n;
}

template <class Table>
inline double g_value(const SampleSet& s, const Table& g, size_t j, bool out) {
  int idx[4];
  double wt[4];
  int n = g_nodes(s, j, out, idx, wt);
  double v = 0;
  for (int p = 0; p < n; ++p) v += wt[p] * g[idx[p]];
  return v;
}

struct State {
  const SampleSet& s;
  std::vector<float> w, y;
  std::vector<double> gg, gg_trial;  // G(θi)·G(θo)/(cos θi cos θo) per sample
  std::vector<double> D, F, G;
  double rd = 0, rs = 1;
  std::vector<uint8_t> has_d, has_f, has_g;
  std::vector<double> g_cos;  // cos θ_k / cos θ_{k-1} of the G nodes (project_g)
  int np = 1;                 // G's azimuth nodes

  explicit State(const SampleSet& set) : s(set) {
    const Axis& a = s.grid.g;
    np = s.grid.g_phi.n;
    g_cos.assign(size_t(a.n), 1.0);
    for (int k = 1; k < a.n; ++k)
      g_cos[k] = std::max(0.0, std::cos(a.node(k))) / std::max(1e-12, std::cos(a.node(k - 1)));
  }

  size_t ncell() const { return s.grid.d_size(); }

  void compute_gg(const std::vector<double>& g, std::vector<double>& out) const {
    out.resize(s.size());
    for (size_t j = 0; j < s.size(); ++j) out[j] = g_value(s, g, j, false) * g_value(s, g, j, true) * s.inv_cc[j];
  }

  double energy(const std::vector<double>& ggv) const {
    double E = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double r = rd + rsd * F[s.f_node[j]] * ggv[j] - y[j];
        E += w[j] * r * r;
      }
    }
    return E;
  }

  void update_d() {
    for (size_t c = 0; c < ncell(); ++c) {
      double num = 0, den = 0;
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double a = rs * F[s.f_node[j]] * gg[j];
        num += w[j] * a * (y[j] - rd);
        den += w[j] * a * a;
      }
      if (den > 0) D[c] = std::max(0.0, num / den);
    }
  }

  void update_f() {
    size_t nf = F.size();
    std::vector<double> num(nf, 0.0), den(nf, 0.0);
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double a = rsd * gg[j];
        num[s.f_node[j]] += w[j] * a * (y[j] - rd);
        den[s.f_node[j]] += w[j] * a * a;
      }
    }
    for (size_t m = 0; m < nf; ++m)
      if (den[m] > 0) F[m] = std::max(0.0, num[m] / den[m]);
  }

  // The shape constraint on G (fitter.h): column by column (each azimuth node) from θ = 0,
  // each G_k is clamped into [G_{k-1}·(cos θ_k / cos θ_{k-1})², G_{k-1}] (non-increasing,
  // falling no faster than cos²). The pole θ = 0 is one direction whatever the azimuth: its
  // nodes share one value. A node no valid sample touches continues its neighbour's G/cos (so
  // the model's level at grazing beyond the data is the level at the data's edge, not a free
  // extrapolation). A feasible table is left unchanged, so the backtracking below ends at the
  // current G at worst.
  void project_g(std::vector<double>& g) const {
    int ng = int(g.size()) / np;
    for (int m = 1; m < np; ++m) g[m] = g[0];
    for (int m = 0; m < np; ++m) {
      for (int k = 1; k < ng - 1; ++k) {
        const size_t i = size_t(k) * np + m, prev = i - np;
        if (!has_g.empty() && !has_g[i]) g[i] = g[prev] * g_cos[k];  // no data: G/cos held
        g[i] = std::clamp(g[i], g[prev] * g_cos[k] * g_cos[k], g[prev]);
      }
      g[size_t(ng - 1) * np + m] = 0;
    }
  }

  // Gauss-Newton step on G with backtracking; returns the new E (or E_cur if rejected).
  double update_g(int& rejected) {
    const int nn = int(G.size()), ng = nn / np;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nn, nn);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nn);
    double E_cur = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        if (w[j] == 0) continue;
        double a = rsd * F[s.f_node[j]] * s.inv_cc[j];
        int ii[4], io[4];
        double wi_[4], wo_[4];
        int ni = g_nodes(s, j, false, ii, wi_), no = g_nodes(s, j, true, io, wo_);
        double gi = 0, go = 0;
        for (int p = 0; p < ni; ++p) gi += wi_[p] * G[ii[p]];
        for (int p = 0; p < no; ++p) go += wo_[p] * G[io[p]];
        double r = rd + rsd * F[s.f_node[j]] * gg[j] - y[j];
        E_cur += w[j] * r * r;
        int idx[8];
        double J[8];
        int n = 0;
        for (int p = 0; p < ni; ++p) idx[n] = ii[p], J[n++] = a * go * wi_[p];
        for (int p = 0; p < no; ++p) idx[n] = io[p], J[n++] = a * gi * wo_[p];
        for (int p = 0; p < n; ++p) {
          double wj = w[j] * J[p];
          g(idx[p]) += wj * r;
          for (int q = 0; q < n; ++q) H(idx[p], idx[q]) += wj * J[q];
        }
      }
    }
    if (!(G[0] > 0)) return E_cur;
    // In the ratio variables — x_0 = G_0 (the pole, shared by every azimuth), x_{k,m} =
    // G_{k,m} / G_{k-1,m} (k = 1 .. n−2) — the shape constraint is a box, x_{k,m} ∈ [c_k², 1]
    // with c_k = cos θ_k / cos θ_{k-1}: a projected Gauss-Newton step (Bertsekas 1982) on them.
    // J: ∂G_{k,m}/∂x_0 = G_{k,m} / x_0 and ∂G_{k,m}/∂x_{j,m} = G_{k,m} / x_{j,m} for j <= k.
    const int nr = (ng - 1) * np;  // G nodes that vary (the horizon row is fixed at 0)
    const int nx = 1 + (ng - 2) * np;
    auto xi = [&](int k, int m) { return k == 0 ? 0 : 1 + (k - 1) * np + m; };
    Eigen::VectorXd x(nx), lo(nx), hi(nx);
    std::vector<uint8_t> x_has(size_t(nx), 0);
    x(0) = G[0];
    lo(0) = 0;
    hi(0) = INFINITY;
    for (int m = 0; m < np; ++m) x_has[0] = x_has[0] || has_g[m];
    for (int k = 1; k < ng - 1; ++k)
      for (int m = 0; m < np; ++m) {
        const int v = xi(k, m);
        x(v) = G[size_t(k) * np + m] / G[size_t(k - 1) * np + m];
        lo(v) = g_cos[k] * g_cos[k];
        hi(v) = 1;
        x_has[v] = has_g[size_t(k) * np + m];
      }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nr, nx);
    for (int k = 0; k < ng - 1; ++k)
      for (int m = 0; m < np; ++m) {
        const int r = k * np + m;
        for (int j = 0; j <= k; ++j) J(r, xi(j, m)) = G[r] / x(xi(j, m));
      }
    Eigen::VectorXd gx = J.transpose() * g.head(nr);
    Eigen::MatrixXd Hx = J.transpose() * H.topLeftCorner(nr, nr) * J;
    // Fixed: no data (x_0: its node untouched; x_k: G/cos held, see project_g), or at a bound
    // with the gradient pointing out of the box.
    std::vector<int> free;
    for (int k = 0; k < nx; ++k) {
      if (!x_has[k] || !(Hx(k, k) > 0)) continue;
      bool at_lo = x(k) <= lo(k) * (1 + 1e-12), at_hi = x(k) >= hi(k) * (1 - 1e-12);
      if ((at_lo && gx(k) > 0) || (at_hi && gx(k) < 0)) continue;
      free.push_back(k);
    }
    if (free.empty()) return E_cur;
    int nf = int(free.size());
    Eigen::MatrixXd Hf(nf, nf);
    Eigen::VectorXd gf(nf);
    for (int p = 0; p < nf; ++p) {
      gf(p) = gx(free[p]);
      for (int q = 0; q < nf; ++q) Hf(p, q) = Hx(free[p], free[q]);
      Hf(p, p) *= 1 + 1e-9;
    }
    Eigen::VectorXd newton = Hf.ldlt().solve(-gf);
    Eigen::VectorXd scaled(nf);  // fallback: the gradient scaled by the diagonal
    for (int p = 0; p < nf; ++p) scaled(p) = -gf(p) / Hf(p, p);
    std::vector<double> trial(G);
    for (const Eigen::VectorXd* delta : {&newton, &scaled}) {
      if (!delta->allFinite()) continue;
      double step = 1.0;
      for (int attempt = 0; attempt < 13; ++attempt, step *= 0.5) {
        Eigen::VectorXd xt = x;
        for (int p = 0; p < nf; ++p) {
          int k = free[p];
          xt(k) = std::clamp(x(k) + step * (*delta)(p), lo(k), hi(k));
        }
        for (int m = 0; m < np; ++m) {
          trial[m] = xt(0);
          for (int k = 1; k < ng - 1; ++k)
            trial[size_t(k) * np + m] = trial[size_t(k - 1) * np + m] * xt(xi(k, m));
          trial[size_t(ng - 1) * np + m] = 0;
        }
        compute_gg(trial, gg_trial);
        double E_new = energy(gg_trial);
        if (E_new <= E_cur) {
          G.swap(trial);
          gg.swap(gg_trial);
          return E_new;
        }
      }
    }
    ++rejected;
    return E_cur;
  }

  void update_rs() {
    double num = 0, den = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double a = D[c] * F[s.f_node[j]] * gg[j];
        num += w[j] * a * (y[j] - rd);
        den += w[j] * a * a;
      }
    }
    if (den > 0) rs = std::max(0.0, num / den);
  }

  void update_rd() {
    double num = 0, den = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        num += w[j] * (y[j] - rsd * F[s.f_node[j]] * gg[j]);
        den += w[j];
      }
    }
    if (den > 0) rd = std::max(0.0, num / den);
  }

  void normalise() {
    double sd = d_cos_integral(D, s.grid), sf = *std::max_element(F.begin(), F.end()), sg = G[0];
    if (!(sd > 0) || !(sf > 0) || !(sg > 0) || !std::isfinite(sd * sf * sg * sg)) return;
    for (auto& v : D) v /= sd;
    for (auto& v : F) v /= sf;
    for (auto& v : G) v /= sg;
    rs *= sd * sf * sg * sg;
    double k = 1.0 / (sg * sg);
    for (auto& v : gg) v *= k;
  }

  void fill_holes() {
    const GridSpec& g = s.grid;
    int nth = g.theta_h.n, nph = g.phi_h.n;
    for (int jh = 0; jh < nph; ++jh) {
      for (int ih = 0; ih < nth; ++ih) {
        if (has_d[size_t(ih) * nph + jh]) continue;
        for (int dist = 1; dist < nth; ++dist) {
          int a = ih - dist, b = ih + dist;
          if (a >= 0 && has_d[size_t(a) * nph + jh]) { D[size_t(ih) * nph + jh] = D[size_t(a) * nph + jh]; break; }
          if (b < nth && has_d[size_t(b) * nph + jh]) { D[size_t(ih) * nph + jh] = D[size_t(b) * nph + jh]; break; }
        }
      }
    }
    int nf = int(F.size());
    for (int m = 0; m < nf; ++m) {
      if (has_f[m]) continue;
      for (int dist = 1; dist < nf; ++dist) {
        if (m - dist >= 0 && has_f[m - dist]) { F[m] = F[m - dist]; break; }
        if (m + dist < nf && has_f[m + dist]) { F[m] = F[m + dist]; break; }
      }
    }
  }
};

}  // namespace

void lobe_values(const SampleSet& s, const BandTables& t, std::vector<float>& out) {
  out.resize(s.size());
  for (size_t c = 0; c < s.grid.d_size(); ++c) {
    const double rsd = double(t.rho_s) * t.D[c];
    for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j)
      out[j] = float(t.rho_d + rsd * t.F[s.f_node[j]] * g_value(s, t.G, j, false) * g_value(s, t.G, j, true) *
                                   s.inv_cc[j]);
  }
}

BandFit fit_band(const SampleSet& s, const float* values, const FitterOptions& opt,
                 const BandTables* init, const float* offset) {
  auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  BandFit out;
  State st(s);
  out.rho_bar = compute_weights(s, values, opt.weights, st.w);
  size_t m = s.size();
  st.y.resize(m);
  std::vector<float> valid_vals;
  for (size_t j = 0; j < m; ++j) {
    st.y[j] = std::isnan(values[j]) ? 0.f : values[j] - (offset ? offset[j] : 0.f);
    if (st.w[j] > 0) {
      ++out.valid;
      valid_vals.push_back(values[j]);
    }
    const double v = std::isnan(values[j]) ? 0.0 : values[j];
    out.E_data += double(st.w[j]) * v * v;
  }
  const GridSpec& g = s.grid;
  st.has_d.assign(g.d_size(), 0);
  st.has_f.assign(size_t(g.theta_d.n), 0);
  st.has_g.assign(g.g_size(), 0);
  for (size_t c = 0; c < g.d_size(); ++c)
    for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j)
      if (st.w[j] > 0) {
        st.has_d[c] = 1;
        st.has_f[s.f_node[j]] = 1;
        for (bool out : {false, true}) {
          int idx[4];
          double wt[4];
          int n = g_nodes(s, j, out, idx, wt);
          for (int p = 0; p < n; ++p)
            if (wt[p] > 0) st.has_g[idx[p]] = 1;
        }
      }
  if (init && !opt.freeze_d) {
    // A warm start from a degenerate neighbour (a zero band: ρs, D, F or G all 0) could never
    // leave it (every block's coefficients would vanish): start cold instead.
    auto mx = [](const std::vector<float>& v) { return v.empty() ? 0.f : *std::max_element(v.begin(), v.end()); };
    if (!(double(init->rho_s) * mx(init->D) * mx(init->F) * mx(init->G) > 0)) init = nullptr;
  }
  if (init) {
    st.D.assign(init->D.begin(), init->D.end());
    st.F.assign(init->F.begin(), init->F.end());
    st.G.assign(init->G.begin(), init->G.end());
    st.rd = init->rho_d;
    st.rs = init->rho_s;
    if (!opt.freeze_g) st.project_g(st.G);
  } else {
    st.D.assign(g.d_size(), 0.0);
    st.F.assign(size_t(g.theta_d.n), 1.0);
    st.G.resize(g.g_size());
    for (int k = 0; k < g.g.n; ++k)
      for (int m = 0; m < g.g_phi.n; ++m)
        st.G[size_t(k) * g.g_phi.n + m] = k == g.g.n - 1 ? 0.0 : std::cos(g.g.node(k));
    st.rs = 1;
    st.rd = 0;
    if (!valid_vals.empty() && opt.fit_rho_d && !offset) {
      auto q = valid_vals.begin() + valid_vals.size() / 10;
      std::nth_element(valid_vals.begin(), q, valid_vals.end());
      st.rd = std::max(0.f, *q);
    }
  }
  st.compute_gg(st.G, st.gg);
  double E = st.energy(st.gg);
  out.trace.push_back({elapsed(), E});
  auto record = [&](int id) {
    if (!opt.record_blocks) return;
    out.block_trace.push_back(st.energy(st.gg));
    out.block_ids.push_back(id);
  };
  if (opt.record_blocks) {
    out.block_trace.push_back(E);
    out.block_ids.push_back(-1);
  }
  // Float data carry a relative rounding of ≤ 6e-8, so E/E_data under (6e-8)² ≈ 4e-15 is
  // noise: below 1e-14 the fit is exact.
  double exact = 1e-14 * out.E_data;
  for (int sweep = 0; sweep < opt.max_sweeps && E > exact; ++sweep) {
    if (!opt.freeze_d) {
      st.update_d();
      record(0);
    }
    st.update_f();
    record(1);
    if (!opt.freeze_g) st.update_g(out.g_rejected);
    record(2);
    st.update_rs();
    record(3);
    if (opt.fit_rho_d) st.update_rd();
    record(4);
    double E_new = st.energy(st.gg);
    if (!opt.freeze_d && !opt.freeze_g) {
      st.normalise();
      record(5);
      if (opt.record_blocks) E_new = out.block_trace.back();
    }
    out.sweeps = sweep + 1;
    out.trace.push_back({elapsed(), E_new});
    double rel = E > 0 ? (E - E_new) / E : 0.0;
    double E_prev_sweep = E;
    E = E_new;
    if (rel < opt.rel_tol || E <= exact || (E_prev_sweep - E) < opt.abs_tol * out.E_data) {
      out.converged = true;
      break;
    }
  }
  if (E <= exact) out.converged = true;
  st.fill_holes();
  out.E = E;
  out.tables.rho_d = float(st.rd);
  out.tables.rho_s = float(st.rs);
  out.tables.D.assign(st.D.begin(), st.D.end());
  out.tables.F.assign(st.F.begin(), st.F.end());
  out.tables.G.assign(st.G.begin(), st.G.end());
  return out;
}

std::vector<BandFit> fit_bands(const Resampled& data, const FitterOptions& opt,
                               const std::vector<BandTables>* init) {
  size_t nb = data.wavelengths.size();
  if (init && init->size() != nb) fail("fit_bands: ", init->size(), " initial tables for ", nb, " bands");
  std::vector<BandFit> fits(nb);
  size_t chains = std::clamp<size_t>(size_t(std::max(1, opt.chains)), 1, nb);
  if (!opt.warm_start || init) chains = nb;
  Progress bar(opt.freeze_d ? "Re-fitting" : "Fitting", nb, "bands", opt.progress);
  tbb::parallel_for(size_t(0), chains, [&](size_t c) {
    size_t b0 = c * nb / chains, b1 = (c + 1) * nb / chains;
    for (size_t b = b0; b < b1; ++b) {
      const BandTables* start = init ? &(*init)[b] : (b > b0 && opt.warm_start ? &fits[b - 1].tables : nullptr);
      fits[b] = fit_band(data.samples, data.band(b), opt, start);
      bar.add();
    }
  });
  bar.done();
  return fits;
}

}  // namespace facet::compress
