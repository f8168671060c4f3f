// The sheared (tilted-facet) GGX conductor (see tilted_conductor.h).
#include "brdf/analytic/tilted_conductor.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet {

namespace {

constexpr float kVisibleMin = 1e-4f;  // wi' = R wi below this cos θ': D·cos sampling instead
constexpr int kLunePsi = 24, kLuneEta = 96;  // lune quadrature (midpoint rule)

}  // namespace

TiltedConductorBrdf::TiltedConductorBrdf(float alpha_x, float alpha_y, float tilt_deg, FresnelSpec fresnel,
                                         bool two_sided)
    : dist_(NdfKind::Ggx, alpha_x, alpha_y), fresnel_(std::move(fresnel)), tilt_deg_(tilt_deg),
      two_sided_(two_sided) {
  if (!(alpha_x > 0 && alpha_y > 0 && std::isfinite(alpha_x) && std::isfinite(alpha_y)))
    fail("tilted_conductor: roughness alpha_x, alpha_y must be positive and finite, got ", alpha_x, ", ",
         alpha_y);
  if (!(tilt_deg >= 0 && tilt_deg <= 45)) fail("tilted_conductor: tilt_deg must lie in [0, 45], got ", tilt_deg);
  const double tau = double(tilt_deg) * kPiD / 180;
  st_ = float(std::sin(tau));
  ct_ = float(std::cos(tau));

  // The lune h.z ≤ 0 < (R h).z: h(ψ, η) = (sin η cos ψ, cos η, −sin η sin ψ), ψ ∈ [0, τ] the
  // angle below the horizon about the y axis, η ∈ [0, π] along the half great circle; its
  // solid angle is sin η dη dψ. The integrand is smooth there (D of the tilted lobe's
  // outskirts), so a 24 × 96 midpoint rule suffices (tests/brdf/test_standins.cpp checks
  // ∫ D cos θh = 1 and the projected areas against an independent quadrature).
  std::vector<Vec3> h;
  std::vector<double> wgt;
  double lz = 0, lx = 0;
  if (tau > 0)
    for (int i = 0; i < kLunePsi; ++i) {
      double psi = tau * (i + 0.5) / kLunePsi;
      for (int j = 0; j < kLuneEta; ++j) {
        double eta = kPiD * (j + 0.5) / kLuneEta;
        Vec3 p{float(std::sin(eta) * std::cos(psi)), float(std::cos(eta)), float(-std::sin(eta) * std::sin(psi))};
        double w = double(dist_.D(to_tilted(p))) * std::sin(eta) * (tau / kLunePsi) * (kPiD / kLuneEta);
        if (!(w > 0)) continue;
        h.push_back(p);
        wgt.push_back(w);
        lz += w * p.z;
        lx += w * p.x;
      }
    }
  // The whole tilted lobe has ∫ D_ggx(R h) h dωh = Rᵀ ẑ = (sin τ, 0, cos τ); the facets are
  // that less the lune.
  norm_ = 1.0 / (double(ct_) - lz);
  riser_ = norm_ * (double(st_) - lx);
  lune_.assign(size_t(kLuneTheta) * kLunePhi, 0.f);
  for (int j = 0; j < kLunePhi; ++j)
    for (int i = 0; i < kLuneTheta; ++i) {
      Vec3 w = spherical_direction(0.5f * kPi * i / (kLuneTheta - 1), -kPi + 2 * kPi * j / (kLunePhi - 1));
      double s = 0;
      for (size_t k = 0; k < h.size(); ++k) s += wgt[k] * std::max(0.f, dot(w, h[k]));
      lune_[size_t(j) * kLuneTheta + i] = float(s);
    }
}

std::string TiltedConductorBrdf::describe() const {
  return str("GGX conductor with tilted facets ", fresnel_.name, ", alpha_x=", dist_.alpha_x(),
             " alpha_y=", dist_.alpha_y(), ", tilt ", tilt_deg_, " deg toward +x");
}

float TiltedConductorBrdf::D(const Vec3& h) const {
  if (!(h.z > 0)) return 0.f;
  return float(norm_ * dist_.D(to_tilted(h)));
}

float TiltedConductorBrdf::lune_area(const Vec3& w) const {
  if (tilt_deg_ == 0.f) return 0.f;
  float tu = std::clamp(theta_of(w) * (2 / kPi), 0.f, 1.f) * (kLuneTheta - 1);
  float pu = std::clamp((phi_of(w) + kPi) * (0.5f / kPi), 0.f, 1.f) * (kLunePhi - 1);
  int i = std::min(int(tu), kLuneTheta - 2), j = std::min(int(pu), kLunePhi - 2);
  float a = tu - i, b = pu - j;
  const float* r0 = lune_.data() + size_t(j) * kLuneTheta + i;
  const float* r1 = r0 + kLuneTheta;
  return (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
}

float TiltedConductorBrdf::projected_area(const Vec3& w) const {
  Vec3 v = to_tilted(w);
  // The whole tilted GGX lobe's projected area toward v: cos θ'(1 + Λ) above its horizon;
  // below it σ(v) = cos θ' + σ(−v) (∫ D h dω = ẑ) = |cos θ'| Λ(v).
  double full = v.z > 0 ? double(v.z) + dist_.cos_lambda(v) : double(dist_.cos_lambda(-v));
  double s = norm_ * std::max(0.0, full - lune_area(w)) + riser_ * std::max(0.f, -w.x);
  // Σ ≥ cos θ holds exactly (the mean normal is ẑ); the max only guards the table's rounding.
  return float(std::max({s, double(std::max(0.f, w.z)), 1e-7}));
}

void TiltedConductorBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                               std::span<float> out) const {
  for (auto& v : out) v = 0.f;
  if (!(wi.z > 0 && wo.z > 0)) return;
  Vec3 h = normalize(wi + wo);
  float d = D(h);
  if (!(d > 0)) return;
  float cd = 0.5f * (dot(wi, h) + dot(wo, h));  // symmetric in wi, wo to the bit
  float common = 0.25f * d / (projected_area(wi) * projected_area(wo));
  if (!(common > 0) || !std::isfinite(common)) return;
  for (size_t k = 0; k < lambda.size(); ++k) out[k] = common * fresnel_.reflectance(cd, lambda[k]);
}

BrdfSample TiltedConductorBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (!(wi.z > 0)) return {};
  Vec3 v = to_tilted(wi), hp;
  if (v.z > kVisibleMin) {
    hp = dist_.sample_h(v, u);
  } else {
    // D·cos in the tilted frame: stretched GGX slopes, |s|² = u/(1 − u) with density
    // 1/(π (1 + |s|²)²) in the unit-roughness space.
    double ux = std::min(double(u.x), 1.0 - 1e-7), r = std::sqrt(ux / (1 - ux)), phi = 2 * kPiD * u.y;
    hp = normalize(Vec3{float(-dist_.alpha_x() * r * std::cos(phi)), float(-dist_.alpha_y() * r * std::sin(phi)), 1.f});
  }
  Vec3 h = from_tilted(hp);
  if (!(dot(wi, h) > 0)) return {};
  Vec3 wo = normalize(reflect(wi, h));
  if (!(wo.z > 0)) return {};  // includes every half vector below the macro horizon
  float p = pdf(wi, wo);
  if (!(p > 0) || !std::isfinite(p)) return {};
  return {wo, p};
}

float TiltedConductorBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  Vec3 h = normalize(wi + wo), hp = to_tilted(h), v = to_tilted(wi);
  if (!(hp.z > 0)) return 0.f;
  double d = dist_.D(hp), p;
  if (v.z > kVisibleMin) {
    // visible normals of v: G1(v) (v·h') D(h')/cos θv, and dωo = 4 (wo·h) dωh with wi·h = wo·h
    p = d / (4.0 * (double(v.z) + dist_.cos_lambda(v)));
  } else {
    float oh = dot(wo, h);
    p = oh > 0 ? d * hp.z / (4.0 * oh) : 0.0;
  }
  return std::isfinite(p) ? float(p) : 0.f;
}

}  // namespace facet
