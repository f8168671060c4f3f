// The compression error apart from the noise (see bias_estimate.h).
#include "analysis/compare/bias_estimate.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"
#include "analysis/compare/error_stats.h"
#include "renderer/image/render_files.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

namespace {

double root(double ms) { return std::sqrt(std::max(ms, 0.0)); }

// Sums over one pixel set, in double (the sets are at most a few million pixels).
struct Accumulated {
  size_t n = 0;
  double z = 0, z2 = 0, observed = 0, noise_a = 0, noise_b = 0;
  void add(double zi, double oi, double na, double nb) {
    ++n;
    z += zi;
    z2 += zi * zi;
    observed += oi;
    noise_a += na;
    noise_b += nb;
  }
  BiasStats stats() const {
    BiasStats s;
    s.count = n;
    if (n == 0) return s;
    const double N = double(n);
    s.bias_ms = z / N;
    // Sample variance of z (N − 1), then the standard error of its mean.
    const double var = n > 1 ? std::max(0.0, (z2 - N * s.bias_ms * s.bias_ms) / (N - 1)) : 0.0;
    s.bias_ms_se = std::sqrt(var / N);
    s.observed_ms = observed / N;
    s.noise_ms_reference = noise_a / N;
    s.noise_ms_other = noise_b / N;
    s.noise_ms = s.noise_ms_reference + s.noise_ms_other;
    return s;
  }
};

}  // namespace

double BiasStats::bias_rms() const { return root(bias_ms); }
double BiasStats::bias_rms_lo() const { return root(bias_ms - 2.0 * bias_ms_se); }
double BiasStats::bias_rms_hi() const { return root(bias_ms + 2.0 * bias_ms_se); }
double BiasStats::observed_rms() const { return root(observed_ms); }
double BiasStats::noise_rms() const { return root(noise_ms); }

NoisyLuminance noisy_luminance(const NoisyRender& r) {
  if (!r.mean || !r.variance) fail(r.name, ": a render's mean and variance are both needed");
  const Image& m = *r.mean;
  const Image& v = *r.variance;
  if (r.spp < 1) fail(r.name, ": ", r.spp, " samples per pixel; the noise estimate needs at least 1");
  if (m.channels < 3 || v.channels < 3 || v.width != m.width || v.height != m.height)
    fail(r.name, ": the variance layer is ", v.width, "x", v.height, "x", v.channels, " but the image is ",
         m.width, "x", m.height, "x", m.channels);
  const bool exact = r.luminance_variance && r.luminance_variance->width > 0;
  if (exact && (r.luminance_variance->width != m.width || r.luminance_variance->height != m.height ||
                r.luminance_variance->channels != 1))
    fail(r.name, ": variance.Y is not a one-channel image of the render's size");
  NoisyLuminance out;
  out.name = r.name;
  out.width = m.width;
  out.height = m.height;
  out.exact_variance = exact;
  out.variance_known = r.spp >= 2;
  const size_t n = m.pixel_count();
  out.mean.resize(n);
  out.variance_of_mean.resize(n);
  for (size_t p = 0; p < n; ++p) {
    const float* c = &m.pixels[p * m.channels];
    const float* s2 = &v.pixels[p * v.channels];
    double var;
    if (exact) {
      var = r.luminance_variance->pixels[p];
    } else {  // Cauchy–Schwarz: sd(Σ w_k X_k) ≤ Σ w_k sd(X_k)
      double sd = 0;
      for (int k = 0; k < 3; ++k) sd += kLuminanceWeights[k] * std::sqrt(std::max(0.0f, s2[k]));
      var = sd * sd;
    }
    out.mean[p] = luminance_of(c);
    if (!std::isfinite(out.mean[p]) || !std::isfinite(var) || var < 0 || (!exact && (s2[0] < 0 || s2[1] < 0 || s2[2] < 0)))
      fail(r.name, ": pixel (", p % m.width, ", ", p / m.width, ") has mean luminance ", out.mean[p],
           " and variance ", var, " (expected finite values and a variance ≥ 0)");
    out.variance_of_mean[p] = var / double(r.spp);
  }
  return out;
}

BiasResult estimate_bias(const NoisyLuminance& a, const NoisyLuminance& b, const std::vector<uint8_t>& mask,
                         const std::vector<uint8_t>& grazing, double floor, int map_radius) {
  const int w = a.width, h = a.height;
  const size_t n = size_t(w) * h;
  if (b.width != w || b.height != h)
    fail(b.name, " is ", b.width, "x", b.height, " but ", a.name, " is ", w, "x", h);
  if (mask.size() != n) fail("bias estimate: the object mask has ", mask.size(), " entries for ", n, " pixels");
  if (!grazing.empty() && grazing.size() != n)
    fail("bias estimate: the grazing flags have ", grazing.size(), " entries for ", n, " pixels");
  if (!(floor > 0) || !std::isfinite(floor)) fail("bias estimate: the luminance floor must be positive, got ", floor);
  if (map_radius < 0 || map_radius > 64) fail("bias estimate: window radius ", map_radius, " outside 0..64");

  BiasResult r;
  r.reference_name = a.name;
  r.other_name = b.name;
  r.width = w;
  r.height = h;
  r.floor = floor;
  r.exact_variance = a.exact_variance && b.exact_variance;
  r.noise_known = a.variance_known && b.variance_known;
  r.map_radius = map_radius;
  r.mask = mask;

  // Per-pixel terms: z = (d² − noise)/r², observed d²/r², the two noise parts /r².
  std::vector<double> z(n, 0.0), noise(n, 0.0);
  Accumulated all, graz, rest;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (!mask[i]) continue;
      double sum = 0;
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const size_t j = size_t(yy) * w + xx;
          if (!mask[j]) continue;
          sum += a.mean[j];
          ++count;
        }
      double ref = count > 0 ? sum / count : a.mean[i];
      if (count == 0) ++r.isolated;
      const double inv = 1.0 / std::pow(std::max(ref, floor), 2);
      const double d = b.mean[i] - a.mean[i];
      const double na = a.variance_of_mean[i] * inv, nb = b.variance_of_mean[i] * inv;
      z[i] = d * d * inv - na - nb;
      noise[i] = na + nb;
      all.add(z[i], d * d * inv, na, nb);
      if (!grazing.empty()) (grazing[i] ? graz : rest).add(z[i], d * d * inv, na, nb);
    }
  if (all.n == 0) fail("bias estimate of ", b.name, " against ", a.name, ": the object mask has no pixel set");
  r.all = all.stats();
  if (!grazing.empty()) {
    r.near_grazing = graz.stats();
    r.rest = rest.stats();
  }

  // Maps: window means over object pixels, then the square root.
  r.bias_map.assign(n, 0.f);
  r.noise_map.assign(n, 0.f);
  const int k = map_radius;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (!mask[i]) continue;
      double sz = 0, sn = 0;
      int count = 0;
      for (int yy = std::max(0, y - k); yy <= std::min(h - 1, y + k); ++yy)
        for (int xx = std::max(0, x - k); xx <= std::min(w - 1, x + k); ++xx) {
          const size_t j = size_t(yy) * w + xx;
          if (!mask[j]) continue;
          sz += z[j];
          sn += noise[j];
          ++count;
        }
      r.bias_map[i] = float(root(sz / count));
      r.noise_map[i] = float(root(sn / count));
    }
  return r;
}

double bias_maps_p99(const BiasResult& r) {
  std::vector<float> shown;
  for (size_t i = 0; i < r.mask.size(); ++i)
    if (r.mask[i]) shown.push_back(std::max(r.bias_map[i], r.noise_map[i]));
  if (shown.empty()) return 0.0;
  std::sort(shown.begin(), shown.end());
  return percentile_sorted(shown, 0.99);
}

bool independent_renders(const ImageMetadata& a, const ImageMetadata& b, std::string* why) {
  auto get = [](const ImageMetadata& m, const char* k) -> const std::string* {
    auto it = m.find(k);
    return it == m.end() ? nullptr : &it->second;
  };
  const std::string *sa = get(a, "facet:seed"), *sb = get(b, "facet:seed");
  const std::string *ra = get(a, "facet:sample_ranges"), *rb = get(b, "facet:sample_ranges");
  if (!sa || !sb || !ra || !rb) {
    if (why) *why = "no facet:seed / facet:sample_ranges metadata: taken as independent renders";
    return true;
  }
  if (*sa != *sb) {
    if (why) *why = "seeds " + *sa + " and " + *sb + ": independent samples";
    return true;
  }
  std::vector<SampleRange> x = parse_sample_ranges(*ra, "facet:sample_ranges"),
                           y = parse_sample_ranges(*rb, "facet:sample_ranges");
  for (const auto& p : x)
    for (const auto& q : y)
      if (p.begin < q.end && q.begin < p.end) {
        if (why)
          *why = "both renders use seed " + *sa + " and share samples (" + *ra + " and " + *rb +
                 "): their noise is correlated, so it cannot be taken apart from the bias; render one with "
                 "another --seed (or disjoint --first-sample ranges)";
        return false;
      }
  if (why) *why = "seed " + *sa + " with disjoint sample ranges " + *ra + " and " + *rb + ": independent samples";
  return true;
}

}  // namespace facet::analysis
