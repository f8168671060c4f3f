// Transfer-matrix thin-film reflectance (see multilayer.h).
//
// For each layer j: cos θj from Snell's law n0 sin θ0 = nj sin θj (complex in general),
// phase δj = 2π nj dj cos θj / λ, tilted admittance ηj = nj cos θj (s) or nj / cos θj (p),
// characteristic matrix Mj = [[cos δj, i sin δj / ηj], [i ηj sin δj, cos δj]].
// [B, C]ᵀ = M1 … MN [1, ηsub]ᵀ and r = (η0 B − C)/(η0 B + C), R = |r|².
#include "brdf/analytic/multilayer.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"
#include "brdf/vec.h"

namespace facet {

using C = std::complex<double>;

ThinFilmStack::ThinFilmStack(double n_incident, std::vector<ThinFilmLayer> layers, C n_substrate)
    : n0_(n_incident), layers_(std::move(layers)), ns_(n_substrate) {
  if (!(n0_ > 0)) fail("thin-film stack: incidence index must be positive, got ", n0_);
  for (const auto& l : layers_)
    if (!(l.n.real() > 0 && l.n.imag() >= 0 && l.thickness_nm >= 0 && std::isfinite(l.thickness_nm)))
      fail("thin-film stack: each layer needs Re n > 0, Im n >= 0 and thickness >= 0");
  if (!(ns_.real() > 0 && ns_.imag() >= 0)) fail("thin-film stack: bad substrate index");
  // Real path: real indices, none below the incidence medium's (no total internal
  // reflection, so every cos θj is real for every incidence).
  real_ = ns_.imag() == 0 && ns_.real() >= n0_;
  for (const auto& l : layers_) real_ = real_ && l.n.imag() == 0 && l.n.real() >= n0_;
}

namespace {

// The matrix above is Macleod's, written for the e^{+iωt} convention in which an absorbing
// index is N = n − ik; the public interface takes n + ik (Born & Wolf, pbrt), so the layers'
// indices are conjugated here. cos θ in a medium of index N for n0 sin θ0: the root with
// Im(N cos θ) ≤ 0, the wave that decays away from the interface.
C cos_in(C N, double n0_sin0) {
  C s = n0_sin0 / N;
  C c = std::sqrt(C(1.0) - s * s);
  if ((N * c).imag() > 0) c = -c;
  return c;
}

double reflect_pol(double n0, double cos0, const std::vector<ThinFilmLayer>& layers, C ns,
                   double lambda_nm, bool p) {
  double sin0 = std::sqrt(std::max(0.0, 1.0 - cos0 * cos0));
  double n0s = n0 * sin0;
  auto admittance = [&](C n, C c) { return p ? n / c : n * c; };
  C eta0 = admittance(C(n0), C(cos0));
  ns = std::conj(ns);
  C cs = cos_in(ns, n0s);
  C B(1.0), Cc = admittance(ns, cs);
  // Multiply from the substrate side up: [B C] = Mj [B C] for j = N … 1.
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    C nj = std::conj(it->n);
    C cj = cos_in(nj, n0s);
    C eta = admittance(nj, cj);
    C delta = 2.0 * kPiD * nj * it->thickness_nm * cj / lambda_nm;
    C cd = std::cos(delta), sd = std::sin(delta);
    C nb = cd * B + C(0, 1) * sd / eta * Cc;
    C nc = C(0, 1) * eta * sd * B + cd * Cc;
    B = nb;
    Cc = nc;
  }
  C r = (eta0 * B - Cc) / (eta0 * B + Cc);
  double R = std::norm(r);
  return std::isfinite(R) ? std::clamp(R, 0.0, 1.0) : 1.0;
}

// The same recurrence in real arithmetic, for the common case of real indices without total
// internal reflection (every cos θj real): δj, cos δj, sin δj are shared by both
// polarisations and B, C are carried as (real, imaginary) pairs. About 20× faster than the
// complex path, which stays the reference (the tests compare the two).
double reflect_real(double n0, double cos0, const std::vector<ThinFilmLayer>& layers, double ns,
                    double lambda_nm) {
  double sin0 = std::sqrt(std::max(0.0, 1.0 - cos0 * cos0));
  double n0s = n0 * sin0;
  auto cos_real = [&](double n) {
    double s = n0s / n;
    return std::sqrt(std::max(0.0, 1.0 - s * s));
  };
  double cs = cos_real(ns);
  double eta0[2] = {n0 * cos0, n0 / cos0}, etas[2] = {ns * cs, ns / cs};
  double b1[2] = {1, 1}, b2[2] = {0, 0}, c1[2] = {etas[0], etas[1]}, c2[2] = {0, 0};
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    double n = it->n.real(), cj = cos_real(n);
    double delta = 2.0 * kPiD * n * it->thickness_nm * cj / lambda_nm;
    double cd = std::cos(delta), sd = std::sin(delta);
    double eta[2] = {n * cj, n / cj};
    for (int p = 0; p < 2; ++p) {
      double se = sd / eta[p], es = eta[p] * sd;
      double nb1 = cd * b1[p] - se * c2[p], nb2 = cd * b2[p] + se * c1[p];
      double nc1 = cd * c1[p] - es * b2[p], nc2 = cd * c2[p] + es * b1[p];
      b1[p] = nb1, b2[p] = nb2, c1[p] = nc1, c2[p] = nc2;
    }
  }
  double R = 0;
  for (int p = 0; p < 2; ++p) {
    double nr = eta0[p] * b1[p] - c1[p], ni = eta0[p] * b2[p] - c2[p];
    double dr = eta0[p] * b1[p] + c1[p], di = eta0[p] * b2[p] + c2[p];
    double r = (nr * nr + ni * ni) / (dr * dr + di * di);
    R += 0.5 * (std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0);
  }
  return R;
}

}  // namespace

double ThinFilmStack::reflectance(double cos_theta, double lambda_nm) const {
  double c = std::clamp(cos_theta, 1e-9, 1.0);  // cos θ → 0: R → 1 for both polarisations
  if (!(lambda_nm > 0)) return 0.0;
  if (real_) return reflect_real(n0_, c, layers_, ns_.real(), lambda_nm);
  return reflectance_complex(c, lambda_nm);
}

double ThinFilmStack::reflectance_complex(double cos_theta, double lambda_nm) const {
  double c = std::clamp(cos_theta, 1e-9, 1.0);
  if (!(lambda_nm > 0)) return 0.0;
  return 0.5 * (reflect_pol(n0_, c, layers_, ns_, lambda_nm, false) +
                reflect_pol(n0_, c, layers_, ns_, lambda_nm, true));
}

}  // namespace facet
