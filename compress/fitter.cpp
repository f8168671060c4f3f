// Alternating weighted least squares fit of the factored model (see fitter.h).
// Contents, in file order: the per-sample lookups (g_nodes, q_value, g_value) and shared steps
// (free_system, fill_line_from_nearest); State, one band's tables and its block updates
// (update_d, update_f, update_g with its ratio variables and line search, update_rs, update_rd,
// update_q, normalise, fill_holes); set_targets and set_start; fit_band (the sweeps);
// fit_band_lobes (greedy lobes, then back-fitting); continue_fit (a re-fit as the continuation
// of a fit); table_curvature (what a change of D or F costs a band's fit, for the spectral
// bases); fit_bands (bands in warm-start chains).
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

// The diffuse shape Q at sample j's incoming (out = false) or outgoing elevation: linear
// between G's elevation nodes (factored_model.h); 1 without a shape.
template <class Table>
inline double q_value(const SampleSet& s, const Table& q, size_t j, bool out) {
  if (q.empty()) return 1.0;
  const int k0 = out ? s.go0[j] : s.gi0[j];
  const double t = out ? s.gto[j] : s.gti[j];
  return t == 0 ? double(q[size_t(k0)]) : (1 - t) * q[size_t(k0)] + t * q[size_t(k0) + 1];
}

// The reduced system of a projected Newton step: H and grad restricted to the `free`
// variables, the diagonal damped by 1e-9 relative (the G and Q blocks).
inline void free_system(const Eigen::MatrixXd& H, const Eigen::VectorXd& grad, const std::vector<int>& free,
                        Eigen::MatrixXd& Hf, Eigen::VectorXd& gf) {
  const int nf = int(free.size());
  Hf.resize(nf, nf);
  gf.resize(nf);
  for (int p = 0; p < nf; ++p) {
    gf(p) = grad(free[p]);
    for (int q = 0; q < nf; ++q) Hf(p, q) = H(free[p], free[q]);
    Hf(p, p) *= 1 + 1e-9;
  }
}

// A table entry no data touch takes the value of the nearest touched entry along one line of
// the table (n entries, `stride` apart from `first`); the nearer lower one on a tie.
template <class T>
void fill_line_from_nearest(std::vector<T>& v, const std::vector<uint8_t>& has, int n, size_t stride, size_t first) {
  for (int i = 0; i < n; ++i) {
    if (has[first + size_t(i) * stride]) continue;
    for (int dist = 1; dist < n; ++dist) {
      if (i - dist >= 0 && has[first + size_t(i - dist) * stride]) {
        v[first + size_t(i) * stride] = v[first + size_t(i - dist) * stride];
        break;
      }
      if (i + dist < n && has[first + size_t(i + dist) * stride]) {
        v[first + size_t(i) * stride] = v[first + size_t(i + dist) * stride];
        break;
      }
    }
  }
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
  // The diffuse shape (factored_model.h): ρd·Q(θi)·Q(θo) on G's elevation nodes; empty: Q ≡ 1.
  std::vector<double> Q, qq;  // qq: Q(θi)·Q(θo) per sample (all 1 without a shape)
  std::vector<uint8_t> has_q;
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

  void compute_qq(const std::vector<double>& q, std::vector<double>& out) const {
    out.assign(s.size(), 1.0);
    if (q.empty()) return;
    for (size_t j = 0; j < s.size(); ++j) out[j] = q_value(s, q, j, false) * q_value(s, q, j, true);
  }

  double energy(const std::vector<double>& ggv) const { return energy(ggv, qq); }
  double energy(const std::vector<double>& ggv, const std::vector<double>& qqv) const {
    double E = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double r = rd * qqv[j] + rsd * F[s.f_node[j]] * ggv[j] - y[j];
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
        num += w[j] * a * (y[j] - rd * qq[j]);
        den += w[j] * a * a;
      }
      if (den > 0) D[c] = std::max(0.0, num / den);
    }
  }

  void update_f(double f_floor) {
    size_t nf = F.size();
    std::vector<double> num(nf, 0.0), den(nf, 0.0);
    for (size_t c = 0; c < ncell(); ++c) {
      double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double a = rsd * gg[j];
        num[s.f_node[j]] += w[j] * a * (y[j] - rd * qq[j]);
        den[s.f_node[j]] += w[j] * a * a;
      }
    }
    for (size_t m = 0; m < nf; ++m)
      if (den[m] > 0) F[m] = std::max(0.0, num[m] / den[m]);
    // The floor (fitter.h, f_floor): each node's minimiser clamped to it, the exact minimiser
    // of the block under that bound (E is separable over F's nodes).
    if (f_floor > 0) {
      const double lo = f_floor * *std::max_element(F.begin(), F.end());
      for (size_t m = 0; m < nf; ++m) F[m] = std::max(F[m], lo);
    }
  }

  // The shape constraint on G (fitter.h; project_g_shape, the one rule for every G): a node no
  // valid sample touches continues its neighbour's G/cos (so the model's level at grazing
  // beyond the data is the level at the data's edge, not a free extrapolation). A feasible
  // table is left unchanged, so the backtracking below ends at the current G at worst.
  void project_g(std::vector<double>& g) const { project_g_shape(g, s.grid, has_g.empty() ? nullptr : &has_g); }

  // The G block: a projected Gauss-Newton step (Bertsekas 1982) in ratio variables, in which
  // the shape constraint is a box — x_0 = G_0 (the pole, shared by every azimuth), x_{k,m} =
  // G_{k,m} / G_{k-1,m} (k = 1 .. n−2) ∈ [c_k², 1], c_k = cos θ_k / cos θ_{k-1} — with
  // backtracking; returns the new E (E_cur and one more `rejected` if no step lowers it).
  double update_g(int& rejected) {
    Eigen::MatrixXd H;
    Eigen::VectorXd grad;
    const double E_cur = g_normal_equations(H, grad);
    if (!(G[0] > 0)) return E_cur;
    GRatios r = g_ratios();
    const int nr = int(r.J.rows());
    Eigen::VectorXd gx = r.J.transpose() * grad.head(nr);
    Eigen::MatrixXd Hx = r.J.transpose() * H.topLeftCorner(nr, nr) * r.J;
    std::vector<int> free = g_free_variables(r, gx, Hx);
    if (free.empty()) return E_cur;
    const int nf = int(free.size());
    Eigen::MatrixXd Hf;
    Eigen::VectorXd gf;
    free_system(Hx, gx, free, Hf, gf);
    Eigen::VectorXd newton = Hf.ldlt().solve(-gf);
    Eigen::VectorXd scaled(nf);  // fallback: the gradient scaled by the diagonal
    for (int p = 0; p < nf; ++p) scaled(p) = -gf(p) / Hf(p, p);
    for (const Eigen::VectorXd* delta : {&newton, &scaled}) {
      double E_new;
      if (delta->allFinite() && g_line_search(r, free, *delta, E_cur, E_new)) return E_new;
    }
    ++rejected;
    return E_cur;
  }

  // Gauss-Newton normal equations of E in the G nodes at the current tables (H = JᵀWJ, grad =
  // JᵀWr over all nodes; each sample touches up to 4 nodes per direction); returns E.
  double g_normal_equations(Eigen::MatrixXd& H, Eigen::VectorXd& grad) const {
    const int nn = int(G.size());
    H = Eigen::MatrixXd::Zero(nn, nn);
    grad = Eigen::VectorXd::Zero(nn);
    double E_cur = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      const double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        if (w[j] == 0) continue;
        const double a = rsd * F[s.f_node[j]] * s.inv_cc[j];
        int ii[4], io[4];
        double wi_[4], wo_[4];
        const int ni = g_nodes(s, j, false, ii, wi_), no = g_nodes(s, j, true, io, wo_);
        double gi = 0, go = 0;
        for (int p = 0; p < ni; ++p) gi += wi_[p] * G[ii[p]];
        for (int p = 0; p < no; ++p) go += wo_[p] * G[io[p]];
        const double r = rd * qq[j] + rsd * F[s.f_node[j]] * gg[j] - y[j];
        E_cur += w[j] * r * r;
        int idx[8];
        double J[8];
        int n = 0;
        for (int p = 0; p < ni; ++p) idx[n] = ii[p], J[n++] = a * go * wi_[p];
        for (int p = 0; p < no; ++p) idx[n] = io[p], J[n++] = a * gi * wo_[p];
        for (int p = 0; p < n; ++p) {
          const double wj = w[j] * J[p];
          grad(idx[p]) += wj * r;
          for (int q = 0; q < n; ++q) H(idx[p], idx[q]) += wj * J[q];
        }
      }
    }
    return E_cur;
  }

  // The ratio variables of the current G, their box, whether data touch them, and the
  // Jacobian of the varying G nodes (all but the horizon row) in them: ∂G_{k,m}/∂x_0 =
  // G_{k,m} / x_0 and ∂G_{k,m}/∂x_{j,m} = G_{k,m} / x_{j,m} for j <= k.
  struct GRatios {
    Eigen::VectorXd x, lo, hi;
    std::vector<uint8_t> has;
    Eigen::MatrixXd J;
  };
  int ratio_index(int k, int m) const { return k == 0 ? 0 : 1 + (k - 1) * np + m; }
  GRatios g_ratios() const {
    const int ng = int(G.size()) / np, nx = 1 + (ng - 2) * np;
    GRatios r;
    r.x.resize(nx);
    r.lo.resize(nx);
    r.hi.resize(nx);
    r.has.assign(size_t(nx), 0);
    r.x(0) = G[0];
    r.lo(0) = 0;
    r.hi(0) = INFINITY;
    for (int m = 0; m < np; ++m) r.has[0] = r.has[0] || has_g[m];
    for (int k = 1; k < ng - 1; ++k)
      for (int m = 0; m < np; ++m) {
        const int v = ratio_index(k, m);
        r.x(v) = G[size_t(k) * np + m] / G[size_t(k - 1) * np + m];
        r.lo(v) = g_cos[k] * g_cos[k];
        r.hi(v) = 1;
        r.has[v] = has_g[size_t(k) * np + m];
      }
    r.J = Eigen::MatrixXd::Zero((ng - 1) * np, nx);
    for (int k = 0; k < ng - 1; ++k)
      for (int m = 0; m < np; ++m) {
        const int row = k * np + m;
        for (int j = 0; j <= k; ++j) r.J(row, ratio_index(j, m)) = G[row] / r.x(ratio_index(j, m));
      }
    return r;
  }

  // The variables the step moves: touched by data (x_0: its node; x_k: otherwise G/cos is
  // held, see project_g), with curvature, and not at a bound with the gradient pointing out.
  static std::vector<int> g_free_variables(const GRatios& r, const Eigen::VectorXd& gx, const Eigen::MatrixXd& Hx) {
    std::vector<int> free;
    for (int k = 0; k < int(r.x.size()); ++k) {
      if (!r.has[k] || !(Hx(k, k) > 0)) continue;
      const bool at_lo = r.x(k) <= r.lo(k) * (1 + 1e-12), at_hi = r.x(k) >= r.hi(k) * (1 - 1e-12);
      if ((at_lo && gx(k) > 0) || (at_hi && gx(k) < 0)) continue;
      free.push_back(k);
    }
    return free;
  }

  // G from ratio variables (the pole row x_0, each column the running product).
  void g_from_ratios(const Eigen::VectorXd& x, std::vector<double>& out) const {
    const int ng = int(G.size()) / np;
    out.resize(G.size());
    for (int m = 0; m < np; ++m) {
      out[m] = x(0);
      for (int k = 1; k < ng - 1; ++k) out[size_t(k) * np + m] = out[size_t(k - 1) * np + m] * x(ratio_index(k, m));
      out[size_t(ng - 1) * np + m] = 0;
    }
  }

  // Steps of 1, 1/2, ... 1/4096 along `delta` (the free variables), each projected onto the
  // box; the first that does not raise E is taken (G and the per-sample caches updated).
  bool g_line_search(const GRatios& r, const std::vector<int>& free, const Eigen::VectorXd& delta, double E_cur,
                     double& E_new) {
    std::vector<double> trial;
    double step = 1.0;
    for (int attempt = 0; attempt < 13; ++attempt, step *= 0.5) {
      Eigen::VectorXd xt = r.x;
      for (size_t p = 0; p < free.size(); ++p) {
        const int k = free[p];
        xt(k) = std::clamp(r.x(k) + step * delta(long(p)), r.lo(k), r.hi(k));
      }
      g_from_ratios(xt, trial);
      compute_gg(trial, gg_trial);
      E_new = energy(gg_trial);
      if (E_new <= E_cur) {
        G.swap(trial);
        gg.swap(gg_trial);
        return true;
      }
    }
    return false;
  }

  void update_rs() {
    double num = 0, den = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        double a = D[c] * F[s.f_node[j]] * gg[j];
        num += w[j] * a * (y[j] - rd * qq[j]);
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
        num += w[j] * qq[j] * (y[j] - rsd * F[s.f_node[j]] * gg[j]);
        den += w[j] * qq[j] * qq[j];
      }
    }
    if (den > 0) rd = std::max(0.0, num / den);
  }

  // The Q block (fitter.h): a projected Gauss-Newton step on the Q nodes data touch (Q appears
  // twice, Q(θi)·Q(θo), like G), projected onto Q ≥ 0 non-increasing in θ, then halved until E
  // does not increase (otherwise Q is left as it is; the current Q is in the shape, so this
  // cannot raise E). Skipped while ρd = 0.
  void update_q() {
    if (Q.empty() || !(rd > 0)) return;
    const int n = int(Q.size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(n);
    double E_cur = 0;
    for (size_t c = 0; c < ncell(); ++c) {
      const double rsd = rs * D[c];
      for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
        if (w[j] == 0) continue;
        const double r = rd * qq[j] + rsd * F[s.f_node[j]] * gg[j] - y[j];
        E_cur += w[j] * r * r;
        const double qi = q_value(s, Q, j, false), qo = q_value(s, Q, j, true);
        const int idx[4] = {s.gi0[j], s.gi0[j] + 1, s.go0[j], s.go0[j] + 1};
        const double J[4] = {rd * (1 - s.gti[j]) * qo, rd * s.gti[j] * qo, rd * (1 - s.gto[j]) * qi,
                             rd * s.gto[j] * qi};
        for (int p = 0; p < 4; ++p) {
          if (J[p] == 0 || idx[p] >= n) continue;
          const double wj = w[j] * J[p];
          grad(idx[p]) += wj * r;
          for (int q = 0; q < 4; ++q)
            if (J[q] != 0 && idx[q] < n) H(idx[p], idx[q]) += wj * J[q];
        }
      }
    }
    std::vector<int> free;
    for (int k = 0; k < n; ++k)
      if (has_q[size_t(k)] && H(k, k) > 0 && !(Q[size_t(k)] <= 0 && grad(k) > 0)) free.push_back(k);
    if (free.empty()) return;
    const int nf = int(free.size());
    Eigen::MatrixXd Hf;
    Eigen::VectorXd gf;
    free_system(H, grad, free, Hf, gf);
    const Eigen::VectorXd delta = Hf.ldlt().solve(-gf);
    if (!delta.allFinite()) return;
    std::vector<double> trial, qq_trial;
    double step = 1.0;
    for (int attempt = 0; attempt < 13; ++attempt, step *= 0.5) {
      trial = Q;
      for (int p = 0; p < nf; ++p) trial[size_t(free[p])] = std::max(0.0, Q[size_t(free[p])] + step * delta(p));
      // The shape: non-increasing in θ (a base can only dim toward grazing, as (1 − F) does);
      // unconstrained, a base under a sharp conductor rose at the horizon into a broad grazing
      // lobe (the fine fit of a GGX α = 0.02 conductor at 70× its data at 87°).
      for (size_t k = 1; k < trial.size(); ++k) trial[k] = std::min(trial[k], trial[k - 1]);
      compute_qq(trial, qq_trial);
      if (energy(gg, qq_trial) <= E_cur) {
        Q.swap(trial);
        qq.swap(qq_trial);
        return;
      }
    }
  }

  void normalise() {
    if (!Q.empty() && Q[0] > 0 && std::isfinite(Q[0]) && Q[0] != 1) {  // Q(0) = 1, ρd takes the scale
      const double q0 = Q[0];
      for (auto& v : Q) v /= q0;
      for (auto& v : qq) v /= q0 * q0;
      rd *= q0 * q0;
    }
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
    // D: the nearest θh node with data in the same φh column; F: the nearest θd node with data
    // in the same φd column (one column without F(θd, φd)); Q: the nearest elevation node.
    for (int jh = 0; jh < g.phi_h.n; ++jh) fill_line_from_nearest(D, has_d, g.theta_h.n, size_t(g.phi_h.n), size_t(jh));
    for (int q = 0; q < g.f_phi.n; ++q) fill_line_from_nearest(F, has_f, g.theta_d.n, size_t(g.f_phi.n), size_t(q));
    if (!Q.empty()) fill_line_from_nearest(Q, has_q, int(Q.size()), 1, 0);
  }
};

}  // namespace

void lobe_values(const SampleSet& s, const BandTables& t, std::vector<float>& out) {
  out.resize(s.size());
  for (size_t c = 0; c < s.grid.d_size(); ++c) {
    const double rsd = double(t.rho_s) * t.D[c];
    for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j)
      out[j] = float(t.rho_d * q_value(s, t.Q, j, false) * q_value(s, t.Q, j, true) +
                     rsd * t.F[s.f_node[j]] * g_value(s, t.G, j, false) * g_value(s, t.G, j, true) * s.inv_cc[j]);
  }
}

namespace {

// The targets y = values − offset, the weights (of the values themselves) and what the data
// touch: D cells, F nodes and G nodes with a valid sample. Fills E_data, rho_bar, valid.
void set_targets(State& st, const float* values, const float* offset, const FitterOptions& opt, BandFit& out) {
  const SampleSet& s = st.s;
  out.rho_bar = compute_weights(s, values, opt.weights, st.w);
  st.y.resize(s.size());
  for (size_t j = 0; j < s.size(); ++j) {
    const double v = std::isnan(values[j]) ? 0.0 : values[j];
    st.y[j] = float(v - (offset ? offset[j] : 0.f));
    out.valid += st.w[j] > 0;
    out.E_data += double(st.w[j]) * v * v;
  }
  const GridSpec& g = s.grid;
  st.has_d.assign(g.d_size(), 0);
  st.has_f.assign(g.f_size(), 0);
  st.has_g.assign(g.g_size(), 0);
  st.has_q.assign(size_t(g.g.n), 0);
  for (size_t c = 0; c < g.d_size(); ++c)
    for (uint32_t j = s.d_begin[c]; j < s.d_begin[c + 1]; ++j) {
      if (!(st.w[j] > 0)) continue;
      st.has_d[c] = 1;
      st.has_f[s.f_node[j]] = 1;
      for (bool o : {false, true}) {
        int idx[4];
        double wt[4];
        const int n = g_nodes(s, j, o, idx, wt);
        for (int p = 0; p < n; ++p)
          if (wt[p] > 0) st.has_g[idx[p]] = 1;
        const int k0 = o ? s.go0[j] : s.gi0[j];
        const float t = o ? s.gto[j] : s.gti[j];
        if (t < 1) st.has_q[size_t(k0)] = 1;
        if (t > 0) st.has_q[size_t(k0) + 1] = 1;
      }
    }
}

// The starting tables: a warm start from `init`, or cold (fitter.h) — F ≡ 1, G = cos, ρs = 1,
// D = 0, and ρd the 10th percentile of the valid values for a lobe that fits ρd alone.
void set_start(State& st, const float* values, const FitterOptions& opt, const BandTables* init, bool alone) {
  const bool with_q = opt.diffuse_shape && opt.fit_rho_d;  // the diffuse shape belongs with ρd (lobe 0)
  double kept_rd = -1;  // ρd of a degenerate warm start, kept
  if (init && !opt.freeze_d) {
    // A warm start from a degenerate neighbour (a zero band: ρs, D, F or G all 0) could never
    // leave it (every block's coefficients would vanish): start the lobe cold instead, keeping
    // its ρd (a diffuse band's whole fit, which a further lobe's back-fitting must not lose).
    auto mx = [](const std::vector<float>& v) { return v.empty() ? 0.f : *std::max_element(v.begin(), v.end()); };
    if (!(double(init->rho_s) * mx(init->D) * mx(init->F) * mx(init->G) > 0)) {
      kept_rd = init->rho_d;
      init = nullptr;
    }
  }
  const GridSpec& g = st.s.grid;
  if (init) {
    st.D.assign(init->D.begin(), init->D.end());
    st.F.assign(init->F.begin(), init->F.end());
    st.G.assign(init->G.begin(), init->G.end());
    st.rd = init->rho_d;
    st.rs = init->rho_s;
    if (!opt.freeze_g) st.project_g(st.G);
    if (with_q) st.Q = init->Q.size() == size_t(g.g.n) ? std::vector<double>(init->Q.begin(), init->Q.end())
                                                       : std::vector<double>(size_t(g.g.n), 1.0);
    return;
  }
  if (with_q) st.Q.assign(size_t(g.g.n), 1.0);
  st.D.assign(g.d_size(), 0.0);
  st.F.assign(g.f_size(), 1.0);
  st.G.resize(g.g_size());
  for (int k = 0; k < g.g.n; ++k)
    for (int m = 0; m < g.g_phi.n; ++m)
      st.G[size_t(k) * g.g_phi.n + m] = k == g.g.n - 1 ? 0.0 : std::cos(g.g.node(k));
  st.rs = 1;
  st.rd = 0;
  if (kept_rd >= 0) {
    st.rd = kept_rd;
    return;
  }
  if (!opt.fit_rho_d || !alone) return;
  std::vector<float> valid_vals;
  for (size_t j = 0; j < st.s.size(); ++j)
    if (st.w[j] > 0) valid_vals.push_back(values[j]);
  if (valid_vals.empty()) return;
  auto q = valid_vals.begin() + valid_vals.size() / 10;
  std::nth_element(valid_vals.begin(), q, valid_vals.end());
  st.rd = std::max(0.f, *q);
}

}  // namespace

BandFit fit_band(const SampleSet& s, const float* values, const FitterOptions& opt,
                 const BandTables* init, const float* offset) {
  auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  BandFit out;
  State st(s);
  set_targets(st, values, offset, opt, out);
  set_start(st, values, opt, init, offset == nullptr);
  st.compute_gg(st.G, st.gg);
  st.compute_qq(st.Q, st.qq);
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
  const double exact = 1e-14 * out.E_data;
  for (int sweep = 0; sweep < opt.max_sweeps && E > exact; ++sweep) {
    if (!opt.freeze_d) {
      st.update_d();
      record(0);
    }
    if (!opt.freeze_f) st.update_f(opt.f_floor);
    record(1);
    if (!opt.freeze_g) st.update_g(out.g_rejected);
    record(2);
    st.update_rs();
    record(3);
    if (opt.fit_rho_d) st.update_rd();
    record(4);
    if (!st.Q.empty() && !opt.freeze_q) {
      st.update_q();
      record(6);
    }
    double E_new = st.energy(st.gg);
    if (!opt.freeze_d && !opt.freeze_g && !opt.freeze_f && !opt.freeze_q) {
      st.normalise();
      record(5);
      if (opt.record_blocks) E_new = out.block_trace.back();
    }
    out.sweeps = sweep + 1;
    out.trace.push_back({elapsed(), E_new});
    const double rel = E > 0 ? (E - E_new) / E : 0.0, drop = E - E_new;
    E = E_new;
    if (rel < opt.rel_tol || E <= exact || drop < opt.abs_tol * out.E_data) {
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
  out.tables.Q.assign(st.Q.begin(), st.Q.end());
  return out;
}

namespace {

// One lobe's fit appended to the band's record (its trace continues the band's clock).
void append_fit(BandFit& band, BandFit&& lobe, double t_start) {
  for (auto& p : lobe.trace) band.trace.push_back({p.seconds + t_start, p.E});
  band.sweeps += lobe.sweeps;
  band.g_rejected += lobe.g_rejected;
  band.E = lobe.E;
  band.converged = lobe.converged;
  band.E_data = lobe.E_data;
  band.rho_bar = lobe.rho_bar;
  band.valid = lobe.valid;
}

}  // namespace

BandFit fit_band_lobes(const SampleSet& s, const float* values, const FitterOptions& opt,
                       const std::vector<BandTables>* init) {
  const int K = std::clamp(opt.lobes, 1, int(kMaxLobes));
  if (init && init->size() != size_t(K)) init = nullptr;
  if (K == 1) return fit_band(s, values, opt, init ? &(*init)[0] : nullptr);
  auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const size_t m = s.size();
  std::vector<BandTables> lobes(static_cast<size_t>(K));
  std::vector<std::vector<float>> lobe_vals(size_t(K), std::vector<float>(m, 0.f));
  std::vector<float> offset(m);
  BandFit out;
  // The others' sum at every sample, in a fixed order (deterministic whatever the threads).
  auto others = [&](int k) {
    std::fill(offset.begin(), offset.end(), 0.f);
    for (int q = 0; q < K; ++q)
      if (q != k)
        for (size_t j = 0; j < m; ++j) offset[j] += lobe_vals[size_t(q)][j];
  };
  auto fit_lobe = [&](int k, const BandTables* start, int sweeps) {
    FitterOptions lo = opt;
    lo.max_sweeps = sweeps;
    lo.weights.log_error = true;  // several lobes: the log-error weight (fitter.h says why)
    lo.fit_rho_d = opt.fit_rho_d && k == 0;  // ρd belongs to lobe 0
    if (k > 0) lo.f_floor = opt.further_lobe_f_floor;
    const double t = elapsed();
    BandFit f = fit_band(s, values, lo, start, k == 0 && !start && !init ? nullptr : offset.data());
    lobes[size_t(k)] = f.tables;
    lobe_values(s, f.tables, lobe_vals[size_t(k)]);  // with ρd: lobe 0's own, the others' 0
    append_fit(out, std::move(f), t);
  };
  if (init) {
    // Warm start (the neighbouring band's lobes): the lobes as given, refined below.
    for (int k = 0; k < K; ++k) {
      lobes[size_t(k)] = (*init)[size_t(k)];
      lobe_values(s, lobes[size_t(k)], lobe_vals[size_t(k)]);
    }
  } else {
    // Greedy: lobe 0 alone (with ρd), then each further lobe on the residual of those before it.
    for (int k = 0; k < K; ++k) {
      others(k);  // the lobes not yet fitted hold 0
      fit_lobe(k, nullptr, opt.max_sweeps);
    }
  }
  // Back-fitting: every lobe again on the residual of all the others, from where it is (one
  // round from a warm start, whose lobes were back-fitted on the neighbouring band already).
  const int rounds = init ? std::min(1, opt.lobe_rounds) : opt.lobe_rounds;
  for (int round = 0; round < rounds; ++round)
    for (int k = 0; k < K; ++k) {
      others(k);
      BandTables start = lobes[size_t(k)];
      fit_lobe(k, &start, opt.lobe_round_sweeps);
    }
  out.tables = lobes[0];
  out.extra_lobes.assign(lobes.begin() + 1, lobes.end());
  for (auto& t : out.extra_lobes) t.rho_d = 0.f;
  return out;
}

void continue_fit(const BandFit& earlier, BandFit& later) {
  const double t_end = earlier.trace.empty() ? 0.0 : earlier.trace.back().seconds;
  for (auto& p : later.trace) p.seconds += t_end;
  later.trace.insert(later.trace.begin(), earlier.trace.begin(), earlier.trace.end());
  later.sweeps += earlier.sweeps;
}

TableCurvature table_curvature(const SampleSet& s, const float* values, const FitterOptions& opt,
                               const BandTables& lobe) {
  FitterOptions o = opt;
  if (o.lobes > 1) o.weights.log_error = true;  // as fit_band_lobes weighs every lobe's fit
  State st(s);
  BandFit out;
  set_targets(st, values, nullptr, o, out);
  st.G.assign(lobe.G.begin(), lobe.G.end());
  st.compute_gg(st.G, st.gg);
  TableCurvature c;
  c.e_data = out.E_data;
  c.d.assign(st.ncell(), 0.0);
  c.f.assign(lobe.F.size(), 0.0);
  const double rs = lobe.rho_s;
  for (size_t cell = 0; cell < st.ncell(); ++cell)
    for (uint32_t j = s.d_begin[cell]; j < s.d_begin[cell + 1]; ++j) {
      const double a = rs * st.gg[j], f = lobe.F[s.f_node[j]], d = lobe.D[cell];
      c.d[cell] += st.w[j] * (a * f) * (a * f);
      c.f[s.f_node[j]] += st.w[j] * (a * d) * (a * d);
    }
  return c;
}

std::vector<BandTables> BandFit::lobes() const {
  std::vector<BandTables> all{tables};
  all.insert(all.end(), extra_lobes.begin(), extra_lobes.end());
  return all;
}

std::vector<BandFit> fit_bands(const Resampled& data, const FitterOptions& opt,
                               const std::vector<std::vector<BandTables>>* init) {
  size_t nb = data.wavelengths.size();
  if (init && init->size() != nb) fail("fit_bands: ", init->size(), " initial tables for ", nb, " bands");
  std::vector<BandFit> fits(nb);
  size_t chains = std::clamp<size_t>(size_t(std::max(1, opt.chains)), 1, nb);
  if (!opt.warm_start || init) chains = nb;
  Progress bar(init ? "Re-fitting" : "Fitting", nb, "bands", opt.progress);
  tbb::parallel_for(size_t(0), chains, [&](size_t c) {
    size_t b0 = c * nb / chains, b1 = (c + 1) * nb / chains;
    for (size_t b = b0; b < b1; ++b) {
      std::vector<BandTables> previous;
      if (!init && b > b0 && opt.warm_start) previous = fits[b - 1].lobes();
      const std::vector<BandTables>* start = init ? &(*init)[b] : (previous.empty() ? nullptr : &previous);
      fits[b] = fit_band_lobes(data.samples, data.band(b), opt, start);
      bar.add();
    }
  });
  bar.done();
  return fits;
}

}  // namespace facet::compress
