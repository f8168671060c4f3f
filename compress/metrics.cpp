// BRDF-space error metrics (see metrics.h).
#include "compress/metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "brdf/angles.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "compress/resample.h"

namespace facet::compress {

namespace {
constexpr float kDeg = kPi / 180.f;

// A pair from Rusinkiewicz angles with a random frame rotation (isotropic draws).
bool pair_from_angles(float th, float ph, float td, float pd, Vec3& wi, Vec3& wo) {
  half_diff_to_dirs({th, ph, td, pd}, wi, wo);
  return wi.z > 0 && wo.z > 0;
}

// One direction at θ ∈ [80°, 89.9°]; the other uniform (half) or near its mirror direction.
bool grazing_pair(std::mt19937_64& rng, bool mirror, Vec3& wi, Vec3& wo) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  float t = (80.f + 9.9f * U(rng)) * kDeg, phi = 2 * kPi * U(rng);
  wi = spherical_direction(t, phi);
  if (mirror) {
    float to = (75.f + 14.9f * U(rng)) * kDeg, dphi = (U(rng) - 0.5f) * 20.f * kDeg;
    wo = spherical_direction(to, phi + kPi + dphi);
  } else {
    wo = sample_uniform_hemisphere({std::min(U(rng), 0.99999994f), std::min(U(rng), 0.99999994f)});
  }
  if (U(rng) < 0.5f) std::swap(wi, wo);
  return wi.z > 0 && wo.z > 0;
}
}  // namespace

ValidationSet make_validation_set(const Brdf& reference, const FactoredBrdf* fitted, int pairs, uint64_t seed) {
  ValidationSet v;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  auto u1 = [&] { return std::min(U(rng), 0.99999994f); };
  auto u2 = [&] { return Vec2{u1(), u1()}; };
  int attempts = 0;
  while (int(v.size()) < pairs && attempts < 20 * pairs) {
    ++attempts;
    Stratum s = Stratum(v.size() % 4);
    Vec3 wi = sample_uniform_hemisphere(u2()), wo;
    bool ok = false;
    switch (s) {
      case Stratum::Uniform:
        wo = sample_uniform_hemisphere(u2());
        ok = true;
        break;
      case Stratum::Sampler: {
        BrdfSample bs = reference.sample(wi, u2());
        ok = bs.pdf > 0;
        wo = bs.wo;
        break;
      }
      case Stratum::Peak:
        if (fitted && fitted->diffuse_weight() < 1.f && (v.size() / 4) % 2 == 1) {
          // The fitted lobe: its sampler's specular branch (u.x past the diffuse weight).
          float w = fitted->diffuse_weight();
          BrdfSample bs = fitted->sample(wi, {w + (1 - w) * u1(), u1()});
          ok = bs.pdf > 0;
          wo = bs.wo;
        } else {
          float u = 0.5f * u1();
          ok = pair_from_angles(kPi / 2 * u * u, 2 * kPi * u1(), 80.f * kDeg * u1(), 2 * kPi * u1(), wi, wo);
        }
        break;
      case Stratum::Grazing:
        ok = grazing_pair(rng, (v.size() / 4) % 2 == 1, wi, wo);
        break;
    }
    if (!ok || !(wi.z > 0) || !(wo.z > 0)) continue;
    v.wi.push_back(wi);
    v.wo.push_back(wo);
    v.stratum.push_back(s);
  }
  return v;
}

ValidationSet grazing_mirror_pairs(int pairs, uint64_t seed) {
  ValidationSet v;
  std::mt19937_64 rng(seed);
  Vec3 wi, wo;
  while (int(v.size()) < pairs)
    if (grazing_pair(rng, true, wi, wo)) {
      v.wi.push_back(wi);
      v.wo.push_back(wo);
      v.stratum.push_back(Stratum::Grazing);
    }
  return v;
}

namespace {
struct Acc {
  double se = 0, sig = 0, le = 0;
  std::vector<float> rel;
  uint64_t n = 0;
  void add(double fm, double fr, double c, double eps) {
    double d = (fm - fr) * c;
    se += d * d;
    sig += fr * c * fr * c;
    double l = std::log1p(std::max(0.0, fm * c)) - std::log1p(std::max(0.0, fr * c));
    le += l * l;
    rel.push_back(float(std::abs(fm - fr) / (std::abs(fr) + eps)));
    ++n;
  }
  ErrorStats stats() {
    ErrorStats s;
    s.count = n;
    if (!n) return s;
    s.rmse = std::sqrt(se / n);
    s.nrmse = sig > 0 ? std::sqrt(se / sig) : (se > 0 ? INFINITY : 0.0);
    s.log_rmse = std::sqrt(le / n);
    auto pct = [&](double p) {
      size_t k = std::min(rel.size() - 1, size_t(p * double(rel.size() - 1) + 0.5));
      std::nth_element(rel.begin(), rel.begin() + k, rel.end());
      return double(rel[k]);
    };
    s.rel_p50 = pct(0.5);
    s.rel_p90 = pct(0.9);
    s.rel_p99 = pct(0.99);
    return s;
  }
};
}  // namespace

SampledValues sample_values(const Brdf& brdf, std::span<const float> wavelengths, const ValidationSet& set) {
  size_t nb = wavelengths.size(), np = set.size();
  auto bb = brdf.bands();
  bool native = bb.size() == nb && std::equal(bb.begin(), bb.end(), wavelengths.begin());
  SampledValues v;
  v.bands = nb;
  v.values.resize(np * nb);
  v.has_data.assign(np, 1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      std::span<float> out(v.values.data() + p * nb, nb);
      v.has_data[p] = brdf.has_data(set.wi[p], set.wo[p]);
      if (native) brdf.eval_bands(set.wi[p], set.wo[p], out);
      else brdf.eval(set.wi[p], set.wo[p], wavelengths, out);
    }
  });
  return v;
}

namespace {
bool usable(double fr) { return fr >= 0 && fr <= kHugeValue; }  // as resample.h masks
}  // namespace

std::vector<float> reference_max(const SampledValues& ref, const ValidationSet& set) {
  std::vector<float> mx(ref.bands, 0.f);
  for (size_t p = 0; p < set.size(); ++p) {
    if (!ref.has_data[p] || set.wi[p].z < kGrazingCos || set.wo[p].z < kGrazingCos) continue;
    for (size_t b = 0; b < ref.bands; ++b)
      if (usable(ref.values[p * ref.bands + b])) mx[b] = std::max(mx[b], ref.values[p * ref.bands + b]);
  }
  return mx;
}

BrdfErrors brdf_errors(const Brdf& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set) {
  return brdf_errors(sample_values(reference, wavelengths, set), model, wavelengths, set);
}

BrdfErrors brdf_errors(const SampledValues& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set) {
  size_t nb = wavelengths.size(), np = set.size();
  if (reference.bands != nb || reference.has_data.size() != np)
    fail("brdf_errors: reference values for ", reference.bands, " bands, ", reference.has_data.size(),
         " pairs; expected ", nb, ", ", np);
  const std::vector<float>& ref = reference.values;
  const std::vector<uint8_t>& has = reference.has_data;
  std::vector<float> fit = sample_values(model, wavelengths, set).values;
  BrdfErrors e;
  e.per_band.resize(nb);
  for (size_t p = 0; p < np; ++p) e.no_data += !has[p];
  Acc all, peak, graz, rest;
  const float cos80 = std::cos(80.f * kPi / 180.f);
  for (size_t b = 0; b < nb; ++b) {
    double mean = 0;
    uint64_t n = 0;
    for (size_t p = 0; p < np; ++p)
      if (has[p] && usable(ref[p * nb + b])) {
        mean += ref[p * nb + b];
        ++n;
      }
    mean = n ? mean / double(n) : 0.0;
    double eps = std::max(1e-3 * mean, 1e-12);
    Acc band;
    for (size_t p = 0; p < np; ++p) {
      if (!has[p]) continue;
      double fr = ref[p * nb + b], fm = fit[p * nb + b];
      if (!usable(fr)) {
        ++e.skipped;
        continue;
      }
      double c = double(set.wi[p].z) * set.wo[p].z;
      band.add(fm, fr, c, eps);
      all.add(fm, fr, c, eps);
      bool g = set.wi[p].z < cos80 || set.wo[p].z < cos80;
      bool pk = p < set.stratum.size() && set.stratum[p] == Stratum::Peak;
      (g ? graz : pk ? peak : rest).add(fm, fr, c, eps);
    }
    e.per_band[b] = band.stats();
  }
  e.reference_max = reference_max(reference, set);
  e.overall = all.stats();
  e.peak = peak.stats();
  e.grazing = graz.stats();
  e.rest = rest.stats();
  return e;
}

BoundCheck check_bound(const Brdf& model, std::span<const float> data_max, const ValidationSet& set) {
  size_t nb = data_max.size(), np = set.size();
  auto mb = model.bands();
  if (mb.size() != nb) fail("check_bound: ", nb, " band maxima for a model with ", mb.size(), " bands");
  std::vector<float> fit = sample_values(model, mb, set).values;
  BoundCheck c;
  for (size_t p = 0; p < np; ++p)
    for (size_t b = 0; b < nb; ++b) {
      if (!(data_max[b] > 0)) continue;
      double q = fit[p * nb + b] / double(data_max[b]);
      if (!(q <= kFitBoundFactor * (1 + 1e-6))) ++c.over;  // NaN counts as over; 1e-6: the f32 clamp
      if (!(q <= c.max_ratio)) {
        c.max_ratio = std::isnan(q) ? INFINITY : q;
        c.band = int(b);
        c.wi = set.wi[p];
        c.wo = set.wo[p];
      }
    }
  return c;
}

}  // namespace facet::compress
