// Truncated SVD of the stacked D tables (see spectral_basis.h).
#include "compress/spectral_basis.h"

#include <Eigen/Dense>
#include <algorithm>

#include "brdf/util/error.h"
#include "compress/half.h"

namespace facet::compress {

DBasis fit_d_basis(const std::vector<BandTables>& bands, int max_rank, double energy, bool half) {
  DBasis out;
  if (bands.empty()) return out;
  size_t nb = bands.size(), ne = bands[0].D.size();
  out.entries = int(ne);
  Eigen::MatrixXd M(nb, ne);
  for (size_t b = 0; b < nb; ++b) {
    if (bands[b].D.size() != ne) fail("spectral basis: band ", b, " has a D of another size");
    for (size_t k = 0; k < ne; ++k) M(b, k) = bands[b].D[k];
  }
  // SVD through the small Gram matrix M Mᵀ (bands × bands): eigenvalues s², vectors U.
  Eigen::MatrixXd gram = M * M.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  Eigen::VectorXd ev = eig.eigenvalues().reverse().cwiseMax(0.0);
  Eigen::MatrixXd U = eig.eigenvectors().rowwise().reverse();
  double total = ev.sum();
  int k = 0;
  double kept = 0;
  int cap = std::min<int>(std::max(1, max_rank), int(nb));
  while (k < cap) {
    if (ev(k) <= 1e-300) break;
    kept += ev(k);
    ++k;
    if (total <= 0 || kept >= energy * total) break;
  }
  k = std::max(k, 1);
  out.rank = k;
  out.energy_fraction = total > 0 ? kept / total : 1.0;
  for (int i = 0; i < int(ev.size()); ++i) out.singular_values.push_back(std::sqrt(ev(i)));
  out.basis.assign(size_t(k) * ne, 0.f);
  out.coeffs.assign(nb * size_t(k), 0.f);
  for (int i = 0; i < k; ++i) {
    double s = std::sqrt(ev(i));
    if (!(s > 0)) continue;
    Eigen::VectorXd v = M.transpose() * U.col(i) / s;  // unit right singular vector
    std::vector<float> row(ne);
    for (size_t e = 0; e < ne; ++e) row[e] = float(v(e));
    if (half) quantise_half(row);
    std::copy(row.begin(), row.end(), out.basis.begin() + size_t(i) * ne);
  }
  // Coefficients by projection onto the stored (float) basis, so the reconstruction is the
  // least-squares one for what is stored.
  for (size_t b = 0; b < nb; ++b)
    for (int i = 0; i < k; ++i) {
      double c = 0;
      for (size_t e = 0; e < ne; ++e) c += M(b, e) * out.basis[size_t(i) * ne + e];
      out.coeffs[b * k + i] = float(c);
    }
  return out;
}

std::vector<float> reconstruct_d(const DBasis& basis, size_t band) {
  std::vector<float> d(size_t(basis.entries), 0.f);
  for (int i = 0; i < basis.rank; ++i) {
    float c = basis.coeffs[band * basis.rank + i];
    const float* row = basis.basis.data() + size_t(i) * basis.entries;
    for (int e = 0; e < basis.entries; ++e) d[e] += c * row[e];
  }
  for (auto& v : d) v = std::max(v, 0.f);
  return d;
}

}  // namespace facet::compress
