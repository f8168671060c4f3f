// Morpho-like structural-colour BRDF (physics and parameters: see morpho.h).
#include "brdf/analytic/morpho.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <vector>

#include "brdf/sampling.h"
#include "brdf/util/error.h"

namespace facet {

namespace {

constexpr float kSampleLambda = 600.f;  // the sampler's λ for αy(λ)
constexpr float kLobeProb = 0.8f;       // probability of sampling the lobe (else cosine)

// Albedo-table grid.
constexpr int kNt = 19, kNp = 7, kNl = 81;  // θ every 5°, φ every 15° on [0°, 90°], λ every 10 nm
constexpr float kL0 = 300.f, kDl = 10.f;
constexpr int kNc = 257;  // cos θ' nodes of the layer-reflectance table used while integrating
constexpr int kQuad = 16; // stratified quadrature points per axis

float ridge_visibility(const Vec3& w, float ratio) {
  float z = std::max(0.f, w.z);
  float d = z + ratio * std::abs(w.y);
  return d > 0 ? z / d : 0.f;
}

ThinFilmStack make_stack(const MorphoParams& p) {
  std::vector<ThinFilmLayer> layers;
  for (int i = 0; i < p.layers; ++i) {
    layers.push_back({p.n_chitin, p.chitin_nm});
    if (i + 1 < p.layers) layers.push_back({1.0, p.air_nm});
  }
  // Below the last lamella: an air gap, then the chitin body of the ridge.
  layers.push_back({1.0, p.air_nm});
  return ThinFilmStack(1.0, std::move(layers), p.n_chitin);
}

}  // namespace

struct MorphoBrdf::AlbedoTable {
  std::vector<float> es;  // [l][p][t]
  float at(int l, int p, int t) const { return es[(size_t(l) * kNp + p) * kNt + t]; }
};

MorphoParams MorphoParams::from(const ModelParams& p) {
  MorphoParams m;
  m.layers = p.get_int("layers", m.layers);
  m.chitin_nm = p.get_float("chitin_nm", m.chitin_nm);
  m.air_nm = p.get_float("air_nm", m.air_nm);
  m.n_chitin = p.get_float("n_chitin", m.n_chitin);
  m.alpha_x = p.get_float("alpha_x", m.alpha_x);
  m.alpha_y = p.get_float("alpha_y", m.alpha_y);
  m.lamella_width_nm = p.get_float("lamella_width_nm", m.lamella_width_nm);
  m.ridge_ratio = p.get_float("ridge_ratio", m.ridge_ratio);
  m.base_albedo = p.get_float("base_albedo", m.base_albedo);
  m.two_sided = p.get_int("two_sided", 0) != 0;
  return m;
}

static void validate(const MorphoParams& p) {
  auto need = [](bool ok, const char* what, double v) {
    if (!ok) fail("morpho: parameter ", what, " out of range, got ", v);
  };
  need(p.layers >= 1 && p.layers <= 50, "layers (1..50)", p.layers);
  need(p.chitin_nm > 0 && p.chitin_nm < 2000, "chitin_nm (0..2000)", p.chitin_nm);
  need(p.air_nm >= 0 && p.air_nm < 2000, "air_nm [0..2000)", p.air_nm);
  need(p.n_chitin >= 1 && p.n_chitin < 4, "n_chitin [1..4)", p.n_chitin);
  need(p.alpha_x >= 1e-3f && p.alpha_x <= 1, "alpha_x [0.001..1]", p.alpha_x);
  need(p.alpha_y >= 1e-3f && p.alpha_y <= 1, "alpha_y [0.001..1]", p.alpha_y);
  need(p.lamella_width_nm >= 100, "lamella_width_nm (>= 100)", p.lamella_width_nm);
  need(p.ridge_ratio >= 0 && p.ridge_ratio <= 10, "ridge_ratio [0..10]", p.ridge_ratio);
  need(p.base_albedo >= 0 && p.base_albedo <= 0.9f, "base_albedo [0..0.9]", p.base_albedo);
}

float MorphoBrdf::alpha_y_at(float lambda) const {
  float d = std::max(0.f, lambda) / (2 * params_.lamella_width_nm);
  return std::min(4.f, std::sqrt(params_.alpha_y * params_.alpha_y + d * d));
}

float MorphoBrdf::base_albedo(float lambda) const {
  return std::clamp(params_.base_albedo * std::exp((lambda - 550.f) / 300.f), 0.f, 0.9f);
}

double MorphoBrdf::layer_reflectance(double cos_theta, double lambda_nm) const {
  return stack_.reflectance(cos_theta, lambda_nm);
}

// fs without the layer reflectance: D_λ G2_λ V V / (4 cos cos); also returns wi·h.
static float lobe(const MicrofacetDistribution& d, const Vec3& wi, const Vec3& wo, float ratio,
                  float* cos_ih) {
  Vec3 h = normalize(wi + wo);
  *cos_ih = dot(wi, h);
  float v = 0.25f * d.D(h) * d.G2_over_cos(wi, wo) * ridge_visibility(wi, ratio) *
            ridge_visibility(wo, ratio);
  return std::isfinite(v) ? v : 0.f;
}

static std::shared_ptr<const MorphoBrdf::AlbedoTable> albedo_table(const MorphoBrdf& m) {
  const MorphoParams& p = m.params();
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const MorphoBrdf::AlbedoTable>> cache;
  std::string key = str(p.layers, ' ', p.chitin_nm, ' ', p.air_nm, ' ', p.n_chitin, ' ', p.alpha_x,
                        ' ', p.alpha_y, ' ', p.lamella_width_nm, ' ', p.ridge_ratio);
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = cache.find(key); it != cache.end()) return it->second;

  auto table = std::make_shared<MorphoBrdf::AlbedoTable>();
  table->es.assign(size_t(kNl) * kNp * kNt, 0.f);
  tbb::parallel_for(0, kNl, [&](int l) {
    float lambda = kL0 + kDl * l;
    // Layer reflectance on cos θ' nodes at this λ (exact TMM), linearly interpolated below.
    std::vector<float> R(kNc);
    for (int c = 0; c < kNc; ++c) R[c] = float(m.layer_reflectance(double(c) / (kNc - 1), lambda));
    auto R_at = [&](float c) {
      float x = std::clamp(c, 0.f, 1.f) * (kNc - 1);
      int i = std::min(kNc - 2, int(x));
      float t = x - i;
      return (1 - t) * R[i] + t * R[i + 1];
    };
    MicrofacetDistribution d(NdfKind::Ggx, p.alpha_x, m.alpha_y_at(lambda));
    for (int ip = 0; ip < kNp; ++ip)
      for (int it = 0; it < kNt; ++it) {
        float theta = std::min(it * (kPi / 2) / (kNt - 1), kPi / 2 - 1e-4f);
        float phi = ip * (kPi / 2) / (kNp - 1);
        Vec3 wi = spherical_direction(theta, phi);
        // E = ∫ fs cos θo dωo, estimated with the visible-normal distribution of d as the
        // density on a stratified grid (midpoints): fs·cos θo / pdf.
        double sum = 0;
        for (int a = 0; a < kQuad; ++a)
          for (int b = 0; b < kQuad; ++b) {
            Vec2 u{(a + 0.5f) / kQuad, (b + 0.5f) / kQuad};
            Vec3 h = d.sample_h(wi, u);
            Vec3 wo = normalize(reflect(wi, h));
            if (!(wo.z > 0)) continue;
            float pdf = d.reflect_pdf(wi, wo, normalize(wi + wo));
            if (!(pdf > 0)) continue;
            float cih;
            float f = lobe(d, wi, wo, p.ridge_ratio, &cih);
            sum += double(f) * R_at(cih) * wo.z / pdf;
          }
        float e = float(sum / (kQuad * kQuad));
        table->es[(size_t(l) * kNp + ip) * kNt + it] = std::clamp(e, 0.f, 1.f);
      }
  });
  cache[key] = table;
  return table;
}

MorphoBrdf::MorphoBrdf(const MorphoParams& params)
    : params_((validate(params), params)),
      stack_(make_stack(params)),
      ndf_(NdfKind::Ggx, params.alpha_x, params.alpha_y),
      sampler_(NdfKind::Ggx, params.alpha_x,
               std::sqrt(params.alpha_y * params.alpha_y +
                         std::pow(kSampleLambda / (2 * params.lamella_width_nm), 2.f))) {
  albedo_ = albedo_table(*this);
}

std::string MorphoBrdf::describe() const {
  const auto& p = params_;
  return str("Morpho-like structural colour: ", p.layers, " chitin lamellae (n=", p.n_chitin,
             ") ", p.chitin_nm, " nm / air ", p.air_nm, " nm, ridge normals GGX alpha_x=",
             p.alpha_x, " alpha_y=", p.alpha_y, " (+ lambda/", 2 * p.lamella_width_nm,
             " nm diffraction), ridge_ratio=", p.ridge_ratio, ", melanin base ", p.base_albedo);
}

float MorphoBrdf::specular(const Vec3& wi, const Vec3& wo, float lambda) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  MicrofacetDistribution d(NdfKind::Ggx, params_.alpha_x, alpha_y_at(lambda));
  float cih;
  float f = lobe(d, wi, wo, params_.ridge_ratio, &cih);
  if (!(f > 0)) return 0.f;
  return f * float(layer_reflectance(cih, lambda));
}

float MorphoBrdf::layer_albedo(const Vec3& w, float lambda) const {
  if (!(w.z > 0)) return 0.f;
  float theta = std::acos(std::clamp(w.z, 0.f, 1.f));
  float phi = std::atan2(std::abs(w.y), std::abs(w.x));  // folded by the x and y mirror symmetries
  auto coord = [](float v, float step, int n, int& i, float& t) {
    float x = std::clamp(v / step, 0.f, float(n - 1));
    i = std::min(n - 2, int(x));
    t = x - i;
  };
  int it, ip, il;
  float tt, tp, tl;
  coord(theta, (kPi / 2) / (kNt - 1), kNt, it, tt);
  coord(phi, (kPi / 2) / (kNp - 1), kNp, ip, tp);
  coord(lambda - kL0, kDl, kNl, il, tl);
  const AlbedoTable& a = *albedo_;
  float v = 0;
  for (int dl = 0; dl < 2; ++dl)
    for (int dp = 0; dp < 2; ++dp)
      for (int dt = 0; dt < 2; ++dt) {
        float w8 = (dl ? tl : 1 - tl) * (dp ? tp : 1 - tp) * (dt ? tt : 1 - tt);
        v += w8 * a.at(il + dl, ip + dp, it + dt);
      }
  return std::clamp(v, 0.f, 1.f);
}

void MorphoBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                      std::span<float> out) const {
  for (auto& v : out) v = 0.f;
  if (!(wi.z > 0 && wo.z > 0)) return;
  for (size_t k = 0; k < lambda.size(); ++k) {
    float l = lambda[k];
    float fs = specular(wi, wo, l);
    float fd = base_albedo(l) * kInvPi * (1 - layer_albedo(wi, l)) * (1 - layer_albedo(wo, l));
    float v = fs + fd;
    out[k] = std::isfinite(v) && v > 0 ? v : 0.f;
  }
}

BrdfSample MorphoBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (!(wi.z > 0)) return {};
  Vec3 wo;
  if (u.x < kLobeProb) {
    Vec2 v{std::min(u.x / kLobeProb, 0x1.fffffep-1f), u.y};
    Vec3 h = sampler_.sample_h(wi, v);
    wo = normalize(reflect(wi, h));
  } else {
    Vec2 v{std::min((u.x - kLobeProb) / (1 - kLobeProb), 0x1.fffffep-1f), u.y};
    wo = sample_cosine_hemisphere(v);
  }
  if (!(wo.z > 0)) return {};
  float p = pdf(wi, wo);
  if (!(p > 0) || !std::isfinite(p)) return {};
  return {wo, p};
}

float MorphoBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  if (!(wi.z > 0 && wo.z > 0)) return 0.f;
  float lobe_pdf = sampler_.reflect_pdf(wi, wo, normalize(wi + wo));
  float p = kLobeProb * lobe_pdf + (1 - kLobeProb) * cosine_hemisphere_pdf(wo.z);
  return std::isfinite(p) ? p : 0.f;
}

}  // namespace facet
