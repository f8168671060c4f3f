// Exact unpolarised Fresnel reflectance (see fresnel.h).
#include "brdf/analytic/fresnel.h"

#include <algorithm>
#include <cmath>
#include <complex>

namespace facet {

double fresnel_conductor(double cos_theta, double eta, double k) {
  using C = std::complex<double>;
  double ci = std::clamp(cos_theta, 0.0, 1.0);
  double si2 = 1.0 - ci * ci;
  C n(eta, k);
  // Snell: cos θt = sqrt(1 − sin²θi / η²), principal branch (Im ≥ 0 for an absorbing medium).
  C ct = std::sqrt(C(1.0) - si2 / (n * n));
  C rs = (ci - n * ct) / (ci + n * ct);
  C rp = (n * ci - ct) / (n * ci + ct);
  double r = 0.5 * (std::norm(rs) + std::norm(rp));
  // |r| ≤ 1 analytically for Im η ≥ 0; clamp the rounding.
  return std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0;
}

double fresnel_dielectric(double cos_theta, double eta) {
  double ci = std::clamp(cos_theta, 0.0, 1.0);
  double st2 = (1.0 - ci * ci) / (eta * eta);
  if (st2 >= 1.0) return 1.0;  // total internal reflection
  double ct = std::sqrt(1.0 - st2);
  double rs = (ci - eta * ct) / (ci + eta * ct);
  double rp = (eta * ci - ct) / (eta * ci + ct);
  double r = 0.5 * (rs * rs + rp * rp);
  return std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0;
}

}  // namespace facet
