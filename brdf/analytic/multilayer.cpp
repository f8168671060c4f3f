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
}

namespace {

// cos θ in a medium of index n for sin θ0 given in the incidence medium; the root with
// Im(n cos θ) ≥ 0 (decaying / forward wave).
C cos_in(C n, double n0_sin0) {
  C s = n0_sin0 / n;
  C c = std::sqrt(C(1.0) - s * s);
  if ((n * c).imag() < 0) c = -c;
  return c;
}

double reflect_pol(double n0, double cos0, const std::vector<ThinFilmLayer>& layers, C ns,
                   double lambda_nm, bool p) {
  double sin0 = std::sqrt(std::max(0.0, 1.0 - cos0 * cos0));
  double n0s = n0 * sin0;
  auto admittance = [&](C n, C c) { return p ? n / c : n * c; };
  C eta0 = admittance(C(n0), C(cos0));
  C cs = cos_in(ns, n0s);
  C B(1.0), Cc = admittance(ns, cs);
  // Multiply from the substrate side up: [B C] = Mj [B C] for j = N … 1.
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    C cj = cos_in(it->n, n0s);
    C eta = admittance(it->n, cj);
    C delta = 2.0 * kPiD * it->n * it->thickness_nm * cj / lambda_nm;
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

}  // namespace

double ThinFilmStack::reflectance(double cos_theta, double lambda_nm) const {
  double c = std::clamp(cos_theta, 1e-9, 1.0);  // cos θ → 0: R → 1 for both polarisations
  if (!(lambda_nm > 0)) return 0.0;
  return 0.5 * (reflect_pol(n0_, c, layers_, ns_, lambda_nm, false) +
                reflect_pol(n0_, c, layers_, ns_, lambda_nm, true));
}

}  // namespace facet
