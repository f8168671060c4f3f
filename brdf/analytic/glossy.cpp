// The glossy-dielectric stand-in with a roughness that falls toward grazing (see glossy.h).
#include "brdf/analytic/glossy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "brdf/analytic/fresnel.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"

namespace facet {

namespace {
constexpr int kNormGrid = 48;         // Ec's quadrature: 2 kNormGrid² visible normals per node
// N's margin for the quadrature's error: 0.3 %, growing to 1.8 % toward grazing (cos θ < 0.1),
// where the horizon cuts the lobe and the 48² grids are off by up to 1.3 % (against a 3000 ×
// 1080 quadrature over half vectors).
double norm_margin(double c) { return 3e-3 + 1.5e-2 * std::clamp(1 - c / 0.1, 0.0, 1.0); }
}  // namespace

GlossyBrdf::GlossyBrdf(float ior, float alpha, float narrowing_exp, SpectrumTable albedo, bool two_sided)
    : ior_(ior), alpha0_(alpha), q_(narrowing_exp), albedo_(std::move(albedo)), two_sided_(two_sided), base_(ior) {
  if (!(ior > 1 && ior < 4)) fail("glossy: ior must lie in (1, 4), got ", ior);
  if (!(alpha >= 1e-3f && alpha <= 1)) fail("glossy: roughness alpha must lie in [0.001, 1], got ", alpha);
  if (!(narrowing_exp >= 0 && narrowing_exp <= 4))
    fail("glossy: narrowing_exp must lie in [0, 4], got ", narrowing_exp);
  for (float a : albedo_.values())
    if (!(a >= 0 && a <= 1)) fail("glossy: albedo must lie in [0, 1], got ", a);
  // N at the nodes c_j = (j/(n−1))² (j = 0: 1e-5, just above the horizon). The coat's albedo
  // with N in place, E_j = Σ_k w_jk / (N_j N(c_jk)), is a sum over the quadrature's samples
  // (weights w_jk, outgoing cosines c_jk) of Ec_j = Σ_k w_jk. Solve E_j ≤ F_j/(1 + m) with N ≥ 1
  // by symmetric scaling (N_j ← N_j·sqrt(E_j (1 + m)/F_j), as Sinkhorn's for a symmetric
  // kernel), then raise each N_j to enforce it outright: raising N only lowers every E, so the
  // bound then holds at every node. ~0.15 s of one core for the 128 nodes.
  struct Term {
    int node;   ///< interval [node, node + 1] of c_jk in the table
    float frac; ///< position within it
    float w;    ///< w_jk
  };
  std::vector<std::vector<Term>> terms(kNormNodes);
  std::vector<double> target(kNormNodes);
  norm_.assign(kNormNodes, 1.f);
  tbb::parallel_for(0, kNormNodes, [&](int j) {  // nodes apart: deterministic
    double t = double(j) / (kNormNodes - 1);
    float c = float(std::max(1e-5, t * t));
    target[size_t(j)] = fresnel_dielectric(c, ior_) / (1 + norm_margin(c));
    double ec = 0;
    for (auto [co, w] : coat_samples(c, kNormGrid)) {
      float u = std::sqrt(std::clamp(co, 0.f, 1.f)) * (kNormNodes - 1);
      int k = std::min(int(u), kNormNodes - 2);
      terms[size_t(j)].push_back({k, u - k, w});
      ec += w;
    }
    norm_[size_t(j)] = float(std::max(1.0, std::sqrt(ec / target[size_t(j)])));  // N_o ≈ N_i at grazing
  });
  auto energies = [&] {
    std::vector<double> e(kNormNodes, 0.0);
    for (int j = 0; j < kNormNodes; ++j) {
      double sum = 0;
      for (const Term& x : terms[size_t(j)])
        sum += x.w / ((1 - x.frac) * norm_[size_t(x.node)] + x.frac * norm_[size_t(x.node) + 1]);
      e[size_t(j)] = sum / norm_[size_t(j)];
    }
    return e;
  };
  for (int it = 0; it < 12; ++it) {
    auto e = energies();
    for (int j = 0; j < kNormNodes; ++j)
      norm_[size_t(j)] = float(std::max(1.0, norm_[size_t(j)] * std::sqrt(e[size_t(j)] / target[size_t(j)])));
  }
  auto e = energies();
  for (int j = 0; j < kNormNodes; ++j) {
    double need = norm_[size_t(j)] * e[size_t(j)] / target[size_t(j)];
    if (need > norm_[size_t(j)]) norm_[size_t(j)] = float(need * (1 + 1e-6));  // (1e-6: float rounding)
  }
  // Ec/F is steep at grazing, where linear interpolation could undercut it between nodes: each
  // node takes the larger of itself and its neighbours, so that the interpolated N stays above
  // the nodes' over both of its intervals wherever N is monotone there.
  std::vector<float> own = norm_;
  for (int j = 0; j < kNormNodes; ++j)
    for (int k = std::max(0, j - 1); k <= std::min(kNormNodes - 1, j + 1); ++k)
      norm_[size_t(j)] = std::max(norm_[size_t(j)], own[size_t(k)]);
}

double GlossyBrdf::coat_raw(const Vec3& wi, const Vec3& wo) const {
  Vec3 h = normalize(wi + wo);
  // wi·h and wo·h agree up to rounding; their sum is the same float either way round, so α
  // and F (and with them fr) are exactly symmetric.
  float cd = 0.5f * (dot(wi, h) + dot(wo, h));
  MicrofacetDistribution dist(NdfKind::Ggx, alpha_at(cd), alpha_at(cd));
  double v = 0.25 * double(dist.D(h)) * dist.G2_over_cos(wi, wo) * fresnel_dielectric(cd, ior_);
  return std::isfinite(v) ? v : 0.0;
}

std::vector<std::pair<float, float>> GlossyBrdf::coat_samples(float c, int n) const {
  // Ec(wi) = ∫ coat cos θo dωo by importance sampling on stratified grids (midpoints of n × n
  // cells of the unit square), from two visible-normal lobes combined by the balance heuristic
  // (Veach 1997): the sampler's α(θi), which fits the peak, and α0 ≥ every α(θd), whose tails
  // cover those of the lobe's rougher side, so that the weight f/p stays bounded.
  Vec3 wi{std::sqrt(std::max(0.f, 1 - c * c)), 0.f, c};
  MicrofacetDistribution peak(NdfKind::Ggx, alpha_at(c), alpha_at(c)), wide(NdfKind::Ggx, alpha0_, alpha0_);
  std::vector<std::pair<float, float>> out;
  for (const MicrofacetDistribution* d : {&peak, &wide})
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) {
        Vec3 h = d->sample_h(wi, {(i + 0.5f) / n, (k + 0.5f) / n});
        if (!(dot(wi, h) > 0)) continue;
        Vec3 wo = normalize(reflect(wi, h));
        if (!(wo.z > 0)) continue;
        Vec3 hh = normalize(wi + wo);
        double p = 0.5 * (double(peak.reflect_pdf(wi, wo, hh)) + wide.reflect_pdf(wi, wo, hh));
        if (p > 0) out.push_back({wo.z, float(coat_raw(wi, wo) * wo.z / p / (2.0 * n * n))});
      }
  return out;
}

float GlossyBrdf::coat_norm(float cos_theta) const {
  float t = std::sqrt(std::clamp(cos_theta, 0.f, 1.f)) * (kNormNodes - 1);
  int j = std::min(int(t), kNormNodes - 2);
  float f = t - j;
  return (1 - f) * norm_[size_t(j)] + f * norm_[size_t(j) + 1];
}

std::string GlossyBrdf::describe() const {
  return str("glossy: Lambertian base under a GGX dielectric coat, ior=", ior_, ", alpha=", alpha0_,
             "*cos(theta_d)^", q_);
}

float GlossyBrdf::alpha_at(float cos_theta_d) const {
  float c = std::clamp(cos_theta_d, 0.f, 1.f);
  float a = q_ == 0.f ? alpha0_ : alpha0_ * std::pow(c, q_);
  return std::max(a, 1e-4f);
}

void GlossyBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                      std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.f);
  if (!(wi.z > 0 && wo.z > 0)) return;
  double coat = coat_raw(wi, wo) / (double(coat_norm(wi.z)) * coat_norm(wo.z));
  const double through = base_.through(wi, wo);
  for (size_t k = 0; k < lambda.size(); ++k) {
    double rho = albedo_(lambda[k]);
    out[k] = float(coat + through * base_.albedo_factor(rho));
  }
}

float GlossyBrdf::coat_weight(const Vec3& wi) const { return base_.coat_weight(wi, albedo_(550.f)); }

// The coat's sampler at the roughness of the mirror configuration, θd = θi: it fits the lobe
// around the peak.
BrdfSample GlossyBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (!(wi.z > 0)) return {};
  const float a = alpha_at(wi.z);
  return CoatedBase::sample_mix(MicrofacetDistribution(NdfKind::Ggx, a, a), coat_weight(wi), wi, u,
                                [this](const Vec3& x, const Vec3& y) { return pdf(x, y); });
}

float GlossyBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  const float a = alpha_at(wi.z);
  return CoatedBase::pdf_mix(MicrofacetDistribution(NdfKind::Ggx, a, a), coat_weight(wi), wi, wo);
}

}  // namespace facet
