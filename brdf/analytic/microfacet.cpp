// Microfacet distributions and Smith masking (see microfacet.h).
#include "brdf/analytic/microfacet.h"

#include <algorithm>
#include <cmath>

namespace facet {

MicrofacetDistribution::MicrofacetDistribution(NdfKind kind, float alpha_x, float alpha_y)
    : kind_(kind),
      ax_(std::clamp(std::isfinite(alpha_x) ? alpha_x : 1.f, 1e-4f, 4.f)),
      ay_(std::clamp(std::isfinite(alpha_y) ? alpha_y : 1.f, 1e-4f, 4.f)) {}

float MicrofacetDistribution::D(const Vec3& h) const {
  if (!(h.z > 0)) return 0.f;
  double x = double(h.x) / ax_, y = double(h.y) / ay_, z = h.z;
  double norm = kPiD * double(ax_) * double(ay_);
  if (kind_ == NdfKind::Ggx) {
    // D = 1 / (π αx αy (x²/αx² + y²/αy² + z²)²), h unit.
    double s = x * x + y * y + z * z;
    return float(1.0 / (norm * s * s));
  }
  // Beckmann: D = exp(−(x²/αx² + y²/αy²)/z²) / (π αx αy z⁴).
  double z2 = z * z;
  double e = (x * x + y * y) / z2;
  if (e > 700) return 0.f;
  return float(std::exp(-e) / (norm * z2 * z2));
}

float MicrofacetDistribution::cos_lambda(const Vec3& w) const {
  double z = std::max(0.f, w.z);
  // s = α(φ)·sin θ = sqrt(αx² wx² + αy² wy²)
  double s = std::sqrt(double(ax_) * ax_ * w.x * w.x + double(ay_) * ay_ * w.y * w.y);
  if (kind_ == NdfKind::Ggx) {
    // Λ = (sqrt(1 + s²/z²) − 1)/2  ⇒  zΛ = (sqrt(z² + s²) − z)/2 = s² / (2 (sqrt(z²+s²) + z)).
    double r = std::sqrt(z * z + s * s) + z;
    return r > 0 ? float(s * s / (2 * r)) : 0.f;
  }
  // Beckmann: a = z/s, Λ = (exp(−a²)/(a√π) − erfc(a))/2  ⇒
  // zΛ = (s·exp(−a²)/√π − z·erfc(a))/2.
  if (s <= 0) return 0.f;
  double a = z / s;
  if (a > 30) return 0.f;
  double v = 0.5 * (s * std::exp(-a * a) / std::sqrt(kPiD) - z * std::erfc(a));
  return float(std::max(0.0, v));
}

float MicrofacetDistribution::G1(const Vec3& w) const {
  if (!(w.z > 0)) return 0.f;
  float d = w.z + cos_lambda(w);
  return d > 0 ? w.z / d : 0.f;
}

float MicrofacetDistribution::G2_over_cos(const Vec3& wi, const Vec3& wo) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  // cos i cos o (1 + Λi + Λo) = ci co + co (ci Λi) + ci (co Λo); > 0 whenever both are above
  // the horizon, since a direction at the horizon has co Λo = α(φ)/2 > 0 (GGX) or α(φ)/(2√π).
  double ci = wi.z, co = wo.z;
  double d = ci * co + co * cos_lambda(wi) + ci * cos_lambda(wo);
  return d > 0 ? float(1.0 / d) : 0.f;
}

Vec3 MicrofacetDistribution::sample_h(const Vec3& wi, Vec2 u) const {
  if (kind_ == NdfKind::Ggx) {
    // Heitz 2018: stretch the view direction, sample the projected hemisphere, unstretch.
    Vec3 vh = normalize(Vec3{ax_ * wi.x, ay_ * wi.y, std::max(wi.z, 0.f)});
    float len2 = vh.x * vh.x + vh.y * vh.y;
    Vec3 t1 = len2 > 0 ? Vec3{-vh.y, vh.x, 0} / std::sqrt(len2) : Vec3{1, 0, 0};
    Vec3 t2 = cross(vh, t1);
    float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    float p1 = r * std::cos(phi), p2 = r * std::sin(phi);
    float s = 0.5f * (1 + vh.z);
    p2 = (1 - s) * std::sqrt(std::max(0.f, 1 - p1 * p1)) + s * p2;
    Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.f, 1 - p1 * p1 - p2 * p2));
    return normalize(Vec3{ax_ * nh.x, ay_ * nh.y, std::max(1e-7f, nh.z)});
  }
  // Beckmann: slopes (−hx/hz, −hy/hz) ~ N(0, diag(αx², αy²)/2), which is D(h)·cos θh.
  double r = std::sqrt(-std::log(std::max(1e-300, 1.0 - double(u.x))));
  double phi = 2 * kPiD * u.y;
  double sx = ax_ * r * std::cos(phi), sy = ay_ * r * std::sin(phi);
  return normalize(Vec3{float(-sx), float(-sy), 1.f});
}

float MicrofacetDistribution::reflect_pdf(const Vec3& wi, const Vec3& wo, const Vec3& h) const {
  if (!(wi.z > 0 && wo.z > 0 && h.z > 0)) return 0.f;
  float d = D(h);
  if (kind_ == NdfKind::Ggx) {
    // D_wi(h) = G1(wi) max(0, wi·h) D(h)/cos θi, and dωo = 4 (wo·h) dωh with wi·h = wo·h:
    // pdf = G1(wi) D(h) / (4 cos θi) = D / (4 (ci + ci Λi)).
    double den = 4.0 * (double(wi.z) + cos_lambda(wi));
    return den > 0 ? float(d / den) : 0.f;
  }
  float oh = dot(wo, h);
  return oh > 0 ? d * h.z / (4 * oh) : 0.f;
}

}  // namespace facet
