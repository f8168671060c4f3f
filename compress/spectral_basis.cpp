// Truncated SVD of the stacked D tables, and its weighted form by alternating least squares (see
// spectral_basis.h).
#include "compress/spectral_basis.h"

#include <Eigen/Dense>
#include <algorithm>

#include "brdf/util/error.h"
#include "compress/half.h"

namespace facet::compress {

DBasis fit_d_basis(const std::vector<BandTables>& bands, int max_rank, double tol, bool half) {
  std::vector<std::vector<float>> rows;
  for (const auto& b : bands) rows.push_back(b.D);
  return fit_table_basis(rows, max_rank, tol, half);
}

namespace {

// The least weight of an entry, as a fraction of its band's mean (fit_table_basis). Measured on
// 195-band stand-ins, `default` (log-RMSE on the validation pairs): at 1e-6 the gold's G basis
// fell to rank 2 after the re-fit (0.0099 against 0.0094 at 1e-3 and unweighted); from 1e-3 to
// 1e-2 the gold, copper, rough blue and both plastics read the same to 2 %.
constexpr double kWeightFloor = 1e-3;

// The coefficients of every band on the rows B (k × entries) in the weights W: each band's
// weighted least squares (a tiny relative ridge keeps a rank-deficient system defined).
Eigen::MatrixXd weighted_coefficients(const Eigen::MatrixXd& T, const Eigen::MatrixXd& W, const Eigen::MatrixXd& B) {
  const long nb = T.rows(), k = B.rows();
  Eigen::MatrixXd C(nb, k);
  for (long b = 0; b < nb; ++b) {
    Eigen::MatrixXd H = B * W.row(b).asDiagonal() * B.transpose();
    H.diagonal().array() += 1e-12 * (H.trace() / double(k) + 1e-300);
    C.row(b) = H.ldlt().solve(B * W.row(b).asDiagonal() * T.row(b).transpose()).transpose();
  }
  return C;
}

// The largest weighted misfit of a band, Σ_e w_be (t_be − C_b·B_e)², with C weighted_coefficients'.
double worst_weighted_misfit(const Eigen::MatrixXd& T, const Eigen::MatrixXd& W, const Eigen::MatrixXd& B) {
  const Eigen::MatrixXd R = T - weighted_coefficients(T, W, B) * B;
  return (W.array() * R.array().square()).rowwise().sum().maxCoeff();
}

// The weighted rank-k basis (fit_table_basis's weights): alternating least squares from the
// rows given, each half-step the exact minimiser of Σ_b Σ_e w_be (t_be − C_b·B_e)² in C or in
// B (so the sum cannot increase), until it falls by less than 1e-6 of itself. Rows come back
// orthonormal (a QR of the rows, the coefficients taking the triangle), so that their f16
// rounding is relative to rows of one scale.
void weighted_rows(const Eigen::MatrixXd& T, const Eigen::MatrixXd& W, std::vector<std::vector<float>>& rows) {
  const long nb = T.rows(), ne = T.cols(), k = long(rows.size());
  Eigen::MatrixXd B(k, ne), C(nb, k);
  for (long i = 0; i < k; ++i)
    for (long e = 0; e < ne; ++e) B(i, e) = rows[size_t(i)][size_t(e)];
  auto solve_c = [&] { C = weighted_coefficients(T, W, B); };
  auto objective = [&] { return (W.array() * (T - C * B).array().square()).sum(); };
  solve_c();
  double prev = objective();
  for (int it = 0; it < 200; ++it) {
    for (long e = 0; e < ne; ++e) {
      Eigen::MatrixXd H = C.transpose() * W.col(e).asDiagonal() * C;
      H.diagonal().array() += 1e-12 * (H.trace() / double(k) + 1e-300);
      B.col(e) = H.ldlt().solve(C.transpose() * W.col(e).asDiagonal() * T.col(e));
    }
    solve_c();
    const double now = objective();
    if (!(prev - now > 1e-6 * prev)) break;
    prev = now;
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(B.transpose());
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(ne, k);
  for (long i = 0; i < k; ++i)
    for (long e = 0; e < ne; ++e) rows[size_t(i)][size_t(e)] = float(Q(e, i));
}

}  // namespace

DBasis fit_table_basis(const std::vector<std::vector<float>>& tables, int max_rank, double tol, bool half,
                       bool signed_values, bool half_coefficients, const std::vector<std::vector<double>>* weights) {
  DBasis out;
  if (tables.empty()) return out;
  struct Row {
    std::vector<float> D;
  };
  std::vector<Row> bands;
  for (const auto& t : tables) bands.push_back({t});
  size_t nb = bands.size(), ne = bands[0].D.size();
  out.entries = int(ne);
  // Rows scaled to unit norm, so every band has the same say in the basis whatever its scale.
  Eigen::MatrixXd M(nb, ne);
  std::vector<double> norm(nb, 0.0);
  for (size_t b = 0; b < nb; ++b) {
    if (bands[b].D.size() != ne) fail("spectral basis: band ", b, " has a table of another size");
    for (size_t k = 0; k < ne; ++k) norm[b] += double(bands[b].D[k]) * bands[b].D[k];
    norm[b] = std::sqrt(norm[b]);
    for (size_t k = 0; k < ne; ++k) M(b, k) = norm[b] > 0 ? bands[b].D[k] / norm[b] : 0.0;
  }
  // SVD through the small Gram matrix M Mᵀ (bands × bands): eigenvalues s², vectors U.
  Eigen::MatrixXd gram = M * M.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  Eigen::VectorXd ev = eig.eigenvalues().reverse().cwiseMax(0.0);
  Eigen::MatrixXd U = eig.eigenvectors().rowwise().reverse();
  double total = ev.sum();
  int cap = std::min<int>(std::max(1, max_rank), int(nb));
  std::vector<std::vector<float>> rows;
  // Per band: residual² = |D_b|² − Σ_i c_bi² for the (numerically) orthonormal stored rows;
  // computed exactly below for the reported figure.
  std::vector<double> left(nb);
  for (size_t b = 0; b < nb; ++b) left[b] = norm[b] * norm[b];
  auto worst = [&] {
    double w = 0;
    for (size_t b = 0; b < nb; ++b)
      if (norm[b] > 0) w = std::max(w, std::sqrt(std::max(0.0, left[b])) / norm[b]);
    return w;
  };
  // With weights, every row up to the cap: the rank is chosen below, in the weights' norm.
  for (int i = 0; i < cap && (weights || worst() > tol); ++i) {
    double s = std::sqrt(ev(i));
    if (!(s > 1e-12 * std::sqrt(std::max(total, 1e-300)))) break;
    Eigen::VectorXd v = M.transpose() * U.col(i) / s;  // unit right singular vector
    std::vector<float> row(ne);
    for (size_t e = 0; e < ne; ++e) row[e] = float(v(e));
    if (half) quantise_half(row);
    for (size_t b = 0; b < nb; ++b) {
      double c = 0;
      for (size_t e = 0; e < ne; ++e) c += double(bands[b].D[e]) * row[e];
      left[b] -= c * c;
    }
    rows.push_back(std::move(row));
  }
  int k = std::max<int>(1, int(rows.size()));
  const bool all_zero = rows.empty();  // tables all zero: one zero row
  if (all_zero) rows.push_back(std::vector<float>(ne, 0.f));
  // Per band, every entry keeps a weight of at least kWeightFloor of the band's mean, so that an
  // entry the samples barely weigh (a node beyond the data, which the fit filled from its
  // neighbour) is still held to its table.
  Eigen::MatrixXd W, T;
  if (weights) {
    if (weights->size() != nb) fail("spectral basis: ", weights->size(), " weight rows for ", nb, " bands");
    W.resize(long(nb), long(ne));
    T.resize(long(nb), long(ne));
    for (size_t b = 0; b < nb; ++b) {
      if ((*weights)[b].size() != ne) fail("spectral basis: band ", b, " has weights of another size");
      double mean = 0;
      for (double x : (*weights)[b]) mean += std::max(0.0, x) / double(ne);
      for (size_t e = 0; e < ne; ++e) {
        W(long(b), long(e)) = std::max(0.0, (*weights)[b][e]) + kWeightFloor * mean + 1e-300;
        T(long(b), long(e)) = bands[b].D[e];
      }
    }
    if (!all_zero) {
      // The smallest rank whose SVD rows, with weighted coefficients, keep every band's
      // weighted misfit within tol (the alternating least squares then lower it further).
      size_t kk = 1;
      for (; kk < rows.size(); ++kk) {
        Eigen::MatrixXd B(static_cast<long>(kk), static_cast<long>(ne));
        for (size_t i = 0; i < kk; ++i)
          for (size_t e = 0; e < ne; ++e) B(long(i), long(e)) = rows[i][e];
        if (worst_weighted_misfit(T, W, B) <= tol) break;
      }
      rows.resize(kk);
      k = int(kk);
      weighted_rows(T, W, rows);
    }
    if (half)
      for (auto& row : rows) quantise_half(row);
  }
  out.rank = k;
  double kept = 0;
  for (int i = 0; i < k && i < int(ev.size()); ++i) kept += ev(i);
  out.energy_fraction = total > 0 ? kept / total : 1.0;
  for (int i = 0; i < int(ev.size()); ++i) out.singular_values.push_back(std::sqrt(ev(i)));
  out.basis.assign(size_t(k) * ne, 0.f);
  for (int i = 0; i < k; ++i) std::copy(rows[i].begin(), rows[i].end(), out.basis.begin() + size_t(i) * ne);
  // Coefficients: least squares on the stored (float/f16) rows, via their small Gram matrix
  // (weighted where weights are given).
  Eigen::MatrixXd B(k, ne);
  for (int i = 0; i < k; ++i)
    for (size_t e = 0; e < ne; ++e) B(i, long(e)) = out.basis[size_t(i) * ne + e];
  Eigen::LDLT<Eigen::MatrixXd> gb(B * B.transpose());
  out.coeffs.assign(nb * size_t(k), 0.f);
  out.max_residual = 0;
  const Eigen::MatrixXd weighted = weights ? weighted_coefficients(T, W, B) : Eigen::MatrixXd();
  for (size_t b = 0; b < nb; ++b) {
    Eigen::VectorXd d(ne);
    for (size_t e = 0; e < ne; ++e) d(long(e)) = bands[b].D[e];
    const Eigen::VectorXd c = weights ? Eigen::VectorXd(weighted.row(long(b)).transpose()) : Eigen::VectorXd(gb.solve(B * d));
    for (int i = 0; i < k; ++i) out.coeffs[b * k + i] = float(c(i));
  }
  if (half_coefficients) {  // each row's coefficients over the bands as a version 8 file stores them
    std::vector<float> column(nb);
    for (int i = 0; i < k; ++i) {
      for (size_t b = 0; b < nb; ++b) column[b] = out.coeffs[b * k + i];
      quantise_half(column);
      for (size_t b = 0; b < nb; ++b) out.coeffs[b * k + i] = column[b];
    }
  }
  for (size_t b = 0; b < nb; ++b) {
    Eigen::VectorXd d(ne);
    for (size_t e = 0; e < ne; ++e) d(long(e)) = bands[b].D[e];
    std::vector<float> r = reconstruct_d(out, b, signed_values);
    double err = 0;
    for (size_t e = 0; e < ne; ++e) err += (double(r[e]) - d(long(e))) * (double(r[e]) - d(long(e)));
    if (norm[b] > 0) out.max_residual = std::max(out.max_residual, std::sqrt(err) / norm[b]);
  }
  return out;
}

std::vector<float> reconstruct_d(const DBasis& basis, size_t band, bool signed_values) {
  std::vector<float> d(size_t(basis.entries), 0.f);
  for (int i = 0; i < basis.rank; ++i) {
    float c = basis.coeffs[band * basis.rank + i];
    const float* row = basis.basis.data() + size_t(i) * basis.entries;
    for (int e = 0; e < basis.entries; ++e) d[e] += c * row[e];
  }
  if (!signed_values)
    for (auto& v : d) v = std::max(v, 0.f);
  return d;
}

}  // namespace facet::compress
