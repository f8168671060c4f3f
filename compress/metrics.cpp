// BRDF-space error metrics (see metrics.h).
#include "compress/metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "brdf/angles.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "compress/fbrdf_file.h"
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

namespace {
// The data-driven half of the peak stratum: n pairs picked without replacement from
// kPeakCandidates·n candidates, each with probability proportional to its band-averaged
// fr·cos θi·cos θo (Efraimidis & Spirakis 2006: the n largest keys ln(u)/w; a candidate of
// weight 0 is never picked), in candidate order. The candidates, in two halves: the first
// over the whole domain (θh = (π/2)·u², φh and φd over the circle, θd < 80°); the second
// around first-half candidates drawn in proportion to their weight (the half vector turned by
// a random angle of scale σ, log-uniform in [0.005, 0.2] rad, θd and φd moved by 2σ), so a
// lobe narrower than the first half's spacing, wherever it is, gets candidates of its own.
struct Candidates {
  std::vector<Vec3> wi, wo, h;
  std::vector<float> theta_d, phi_d;
  std::vector<double> w;
  void add(float th, float ph, float td, float pd) {
    Vec3 i, o;
    bool ok = pair_from_angles(th, ph, td, pd, i, o);
    wi.push_back(ok ? i : Vec3{0, 0, -1});  // below the horizon: weight 0
    wo.push_back(ok ? o : Vec3{0, 0, -1});
    h.push_back(spherical_direction(th, ph));
    theta_d.push_back(td);
    phi_d.push_back(pd);
  }
  // Weights of candidates [from, size()): band-averaged usable values times the cosines.
  void weigh(const Brdf& ref, size_t from) {
    auto bands = ref.bands();
    const bool native = !bands.empty();
    const float l550[1] = {550.f};
    const size_t nb = native ? bands.size() : 1;
    w.resize(wi.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<size_t>(from, wi.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      std::vector<float> v(nb);
      for (size_t k = r.begin(); k != r.end(); ++k) {
        if (!(wi[k].z > 0) || !(wo[k].z > 0) || !ref.has_data(wi[k], wo[k])) continue;
        if (native) ref.eval_bands(wi[k], wo[k], v);
        else ref.eval(wi[k], wo[k], l550, v);
        double sum = 0;
        int cnt = 0;
        for (float x : v)
          if (x >= 0 && x <= kHugeValue) {  // usable, as resample.h masks
            sum += x;
            ++cnt;
          }
        if (cnt) w[k] = sum / cnt * double(wi[k].z) * wo[k].z;
      }
    });
  }
};

void data_peak_pairs(const Brdf& ref, int n, uint64_t seed, std::vector<Vec3>& wi, std::vector<Vec3>& wo) {
  wi.clear();
  wo.clear();
  if (n <= 0) return;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto u1 = [&] { return float(std::min(U(rng), 0.99999994)); };
  auto gauss = [&] {  // Box–Muller, one of the pair
    double a = 1.0 - U(rng), b = U(rng);
    return float(std::sqrt(-2.0 * std::log(a)) * std::cos(2 * kPiD * b));
  };
  const size_t m = size_t(n) * kPeakCandidates, m1 = m / 2;
  const float td_max = 80.f * kDeg;
  Candidates c;
  for (size_t k = 0; k < m1; ++k) {
    float u = u1(), ph = 2 * kPi * u1(), td = td_max * u1(), pd = 2 * kPi * u1();
    c.add(kPi / 2 * u * u, ph, td, pd);
  }
  c.weigh(ref, 0);
  double total = 0;
  for (size_t k = 0; k < m1; ++k) total += c.w[k];
  if (total > 0) {
    // Parents in proportion to weight: systematic resampling over the cumulative weights.
    const size_t m2 = m - m1;
    double step = total / double(m2), t = step * U(rng), acc = 0;
    size_t parent = 0;
    for (size_t k = 0; k < m2; ++k, t += step) {
      while (parent + 1 < m1 && acc + c.w[parent] <= t) acc += c.w[parent++];
      float sigma = float(0.005 * std::exp(std::log(40.0) * U(rng)));
      Vec3 h = c.h[parent] + sigma * Vec3{gauss(), gauss(), gauss()};
      if (h.z < 0) h.z = -h.z;
      h = normalize(h);
      float td = std::abs(c.theta_d[parent] + 2 * sigma * gauss());
      if (td > td_max) td = std::max(0.f, 2 * td_max - td);
      float pd = c.phi_d[parent] + 2 * sigma * gauss() / std::max(0.05f, std::sin(c.theta_d[parent]));
      c.add(theta_of(h), phi_of(h), td, pd);
    }
    c.weigh(ref, m1);
  }
  std::vector<std::pair<double, uint32_t>> keys;  // (key, candidate)
  keys.reserve(c.w.size());
  for (size_t k = 0; k < c.w.size(); ++k) {
    double u = 1.0 - U(rng);  // (0, 1]
    if (c.w[k] > 0) keys.push_back({std::log(u) / c.w[k], uint32_t(k)});
  }
  auto better = [](const std::pair<double, uint32_t>& a, const std::pair<double, uint32_t>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  if (keys.size() > size_t(n)) {
    std::nth_element(keys.begin(), keys.begin() + n, keys.end(), better);
    keys.resize(size_t(n));
  }
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  for (const auto& kv : keys) {
    wi.push_back(c.wi[kv.second]);
    wo.push_back(c.wo[kv.second]);
  }
}
}  // namespace

uint64_t validation_seed(const Brdf& reference) {
  // The band kind, the bands, and the values (all bands, or at 550 nm) and data coverage at
  // kSeedProbes fixed pairs: what the input is, not where it was read from.
  constexpr int kSeedProbes = 16;
  auto bands = reference.bands();
  const bool native = !bands.empty();
  const float l550[1] = {550.f};
  std::vector<float> v(native ? bands.size() : 1);
  uint8_t kind = uint8_t(reference.band_kind());
  uint64_t h = fnv1a64(&kind, 1);
  if (native) h = fnv1a64(bands.data(), bands.size() * sizeof(float), h);
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  for (int k = 0; k < kSeedProbes; ++k) {
    Vec3 wi = sample_uniform_hemisphere({std::min(U(rng), 0.99999994f), std::min(U(rng), 0.99999994f)});
    Vec3 wo = sample_uniform_hemisphere({std::min(U(rng), 0.99999994f), std::min(U(rng), 0.99999994f)});
    uint8_t has = reference.has_data(wi, wo) ? 1 : 0;
    if (native) reference.eval_bands(wi, wo, v);
    else reference.eval(wi, wo, l550, v);
    h = fnv1a64(&has, 1, h);
    h = fnv1a64(v.data(), v.size() * sizeof(float), h);
  }
  return h;
}

ValidationSet make_validation_set(const Brdf& reference, int pairs, uint64_t seed) {
  ValidationSet v;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  auto u1 = [&] { return std::min(U(rng), 0.99999994f); };
  auto u2 = [&] { return Vec2{u1(), u1()}; };
  // Every other peak pair (odd rounds of four) is data-driven: about an eighth of the pairs.
  std::vector<Vec3> dwi, dwo;
  data_peak_pairs(reference, std::max(0, pairs) / 8 + 1, seed, dwi, dwo);
  size_t next = 0;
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
        if ((v.size() / 4) % 2 == 1 && next < dwi.size()) {
          // Where the reference's own values are large (data_peak_pairs).
          wi = dwi[next];
          wo = dwo[next];
          ++next;
          ok = true;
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

LocalBoundCheck check_local_bound(const Brdf& model, const Resampled& data, const ValidationSet& set) {
  const SampleSet& s = data.samples;
  const GridSpec& g = s.grid;
  const size_t nb = data.wavelengths.size(), m = s.size(), np = set.size();
  if (model.bands().size() != nb)
    fail("check_local_bound: data of ", nb, " bands for a model with ", model.bands().size(), " bands");
  if (data.values.size() != nb * m || s.node.size() != m || s.d_begin.size() != g.d_size() + 1)
    fail("check_local_bound: the resampled data are incomplete (", data.values.size(), " values, ", s.node.size(),
         " node indices for ", m, " samples of ", nb, " bands)");
  // The floor of each band: kLocalBoundFloor × the cosine-weighted mean of its valid values.
  std::vector<double> floor(nb, 0.0);
  for (size_t b = 0; b < nb; ++b) {
    const float* v = data.band(b);
    double sw = 0, swv = 0;
    for (size_t j = 0; j < m; ++j)
      if (!std::isnan(v[j])) {
        sw += s.wvi[j];
        swv += double(s.wvi[j]) * v[j];
      }
    floor[b] = sw > 0 ? kLocalBoundFloor * swv / sw : 0.0;
  }
  const std::vector<float> fit = sample_values(model, data.wavelengths, set).values;
  // φd: reduced to [0, π) by reciprocity; periodic with period π when the axis covers [0, π]
  // (its node 0 and node n − 1 are then neighbours across φd = 0).
  Axis pd = g.phi_d;
  if (pd.n > 1 && pd.spacing == Spacing::Uniform && pd.nodes == Nodes::CellCentres && pd.lo == 0.f &&
      std::abs(pd.hi - kPi) < 1e-5f)
    pd.periodic = true;
  const size_t nph = size_t(g.phi_h.n), ntd = size_t(g.theta_d.n), npd = size_t(g.phi_d.n);
  struct PairResult {
    double q = 0;
    int band = -1;
    float local_max = 0;
    uint32_t over = 0, checked = 0;
  };
  std::vector<PairResult> res(np);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 64), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<float> lm(nb);
    std::vector<uint8_t> valid(nb);
    for (size_t p = r.begin(); p != r.end(); ++p) {
      const Vec3 &wi = set.wi[p], &wo = set.wo[p];
      if (!(wi.z >= kGrazingCos) || !(wo.z >= kGrazingCos)) continue;
      HalfDiff a = dirs_to_half_diff(wi, wo);
      float phi_d = a.phi_d < 0 ? a.phi_d + kPi : a.phi_d;
      const Lerp l[4] = {g.theta_h.lerp(a.theta_h), g.phi_h.lerp(a.phi_h), g.theta_d.lerp(a.theta_d), pd.lerp(phi_d)};
      std::fill(lm.begin(), lm.end(), 0.f);
      std::fill(valid.begin(), valid.end(), uint8_t(1));
      bool whole = true;
      for (int corner = 0; corner < 16 && whole; ++corner) {
        int i[4];
        for (int k = 0; k < 4; ++k) i[k] = (corner >> k) & 1 ? l[k].i1 : l[k].i0;
        size_t c = size_t(i[0]) * nph + size_t(i[1]);
        uint32_t flat = uint32_t((c * ntd + size_t(i[2])) * npd + size_t(i[3]));
        auto first = s.node.begin() + s.d_begin[c], last = s.node.begin() + s.d_begin[c + 1];
        auto it = std::lower_bound(first, last, flat);
        if (it == last || *it != flat) {  // a node masked by geometry (below the horizon, grazing)
          whole = false;
          break;
        }
        size_t j = size_t(it - s.node.begin());
        for (size_t b = 0; b < nb; ++b) {
          float v = data.values[b * m + j];
          if (std::isnan(v)) valid[b] = 0;  // a masked value (no data, NaN, ...)
          else lm[b] = std::max(lm[b], v);
        }
      }
      if (!whole) continue;
      PairResult& pr = res[p];
      for (size_t b = 0; b < nb; ++b) {
        if (!valid[b]) continue;
        ++pr.checked;
        double fm = fit[p * nb + b], den = double(lm[b]) + floor[b];
        double q = den > 0 ? fm / den : (fm > 0 ? INFINITY : fm == 0 ? 0.0 : NAN);
        if (!(q <= kLocalBoundFactor)) ++pr.over;  // NaN counts as over
        if (std::isnan(q)) q = INFINITY;
        if (q > pr.q || pr.band < 0) {
          pr.q = q;
          pr.band = int(b);
          pr.local_max = lm[b];
        }
      }
    }
  });
  LocalBoundCheck c;
  for (size_t p = 0; p < np; ++p) {
    const PairResult& pr = res[p];
    c.over += pr.over;
    c.checked += pr.checked;
    if (pr.band >= 0 && (pr.q > c.max_ratio || c.band < 0)) {
      c.max_ratio = pr.q;
      c.band = pr.band;
      c.wi = set.wi[p];
      c.wo = set.wo[p];
      c.model = fit[p * nb + size_t(pr.band)];
      c.local_max = pr.local_max;
      c.floor = float(floor[size_t(pr.band)]);
    }
  }
  return c;
}

}  // namespace facet::compress
