// BRDF-space error metrics (see metrics.h).
#include "compress/metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "brdf/sampling.h"

namespace facet::compress {

ValidationSet make_validation_set(const Brdf& reference, int pairs, uint64_t seed) {
  ValidationSet v;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  auto u2 = [&] { return Vec2{std::min(U(rng), 0.99999994f), std::min(U(rng), 0.99999994f)}; };
  int attempts = 0;
  while (int(v.size()) < pairs && attempts < 20 * pairs) {
    ++attempts;
    Vec3 wi = sample_uniform_hemisphere(u2());
    Vec3 wo;
    if (v.size() % 2 == 0) {
      wo = sample_uniform_hemisphere(u2());
    } else {
      BrdfSample s = reference.sample(wi, u2());
      if (!(s.pdf > 0) || !(s.wo.z > 0)) continue;
      wo = s.wo;
    }
    if (!(wi.z > 0) || !(wo.z > 0)) continue;
    v.wi.push_back(wi);
    v.wo.push_back(wo);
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

BrdfErrors brdf_errors(const Brdf& reference, const Brdf& model, std::span<const float> wavelengths,
                       const ValidationSet& set) {
  size_t nb = wavelengths.size(), np = set.size();
  auto rb = reference.bands();
  bool native = rb.size() == nb && std::equal(rb.begin(), rb.end(), wavelengths.begin());
  auto mb = model.bands();
  bool model_native = mb.size() == nb && std::equal(mb.begin(), mb.end(), wavelengths.begin());
  std::vector<float> ref(np * nb), fit(np * nb);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 64), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      std::span<float> ro(ref.data() + p * nb, nb), fo(fit.data() + p * nb, nb);
      if (native) reference.eval_bands(set.wi[p], set.wo[p], ro);
      else reference.eval(set.wi[p], set.wo[p], wavelengths, ro);
      if (model_native) model.eval_bands(set.wi[p], set.wo[p], fo);
      else model.eval(set.wi[p], set.wo[p], wavelengths, fo);
    }
  });
  BrdfErrors e;
  e.per_band.resize(nb);
  Acc all, graz, rest;
  const float cos80 = std::cos(80.f * kPi / 180.f);
  for (size_t b = 0; b < nb; ++b) {
    double mean = 0;
    uint64_t n = 0;
    for (size_t p = 0; p < np; ++p)
      if (std::isfinite(ref[p * nb + b])) {
        mean += ref[p * nb + b];
        ++n;
      }
    mean = n ? mean / double(n) : 0.0;
    double eps = std::max(1e-3 * mean, 1e-12);
    Acc band;
    for (size_t p = 0; p < np; ++p) {
      double fr = ref[p * nb + b], fm = fit[p * nb + b];
      if (!std::isfinite(fr)) {
        ++e.skipped;
        continue;
      }
      double c = double(set.wi[p].z) * set.wo[p].z;
      band.add(fm, fr, c, eps);
      all.add(fm, fr, c, eps);
      bool g = set.wi[p].z < cos80 || set.wo[p].z < cos80;
      (g ? graz : rest).add(fm, fr, c, eps);
    }
    e.per_band[b] = band.stats();
  }
  e.overall = all.stats();
  e.grazing = graz.stats();
  e.non_grazing = rest.stats();
  return e;
}

}  // namespace facet::compress
