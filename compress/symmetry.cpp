// The half-turn symmetry of a BRDF, measured (see symmetry.h).
#include "compress/symmetry.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "brdf/sampling.h"

namespace facet::compress {

Symmetry measure_symmetry(const Brdf& brdf, std::span<const float> wavelengths, int pairs, uint64_t seed) {
  const auto own = brdf.bands();
  const bool native = !own.empty() && own.size() == wavelengths.size() &&
                      std::equal(own.begin(), own.end(), wavelengths.begin());
  const size_t nb = native ? own.size() : wavelengths.size();
  std::vector<float> a(nb), b(nb), r(nb);
  auto values = [&](const Vec3& wi, const Vec3& wo, std::vector<float>& out) {
    if (native) brdf.eval_bands(wi, wo, out);
    else brdf.eval(wi, wo, wavelengths, out);
  };
  auto rotate = [](const Vec3& w, float c, float s) { return Vec3{c * w.x - s * w.y, s * w.x + c * w.y, w.z}; };
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 0.99999994f);
  Symmetry out;
  double sum_h = 0, sum_r = 0;
  int n = 0;
  // The pair's relative difference, band-summed: |Σ|f − f'|| / Σ (f + f')/2, in [0, 2].
  auto rel = [&](const std::vector<float>& x, const std::vector<float>& y) {
    double d = 0, m = 0;
    for (size_t k = 0; k < nb; ++k) {
      if (!std::isfinite(x[k]) || !std::isfinite(y[k])) continue;
      d += std::abs(double(x[k]) - y[k]);
      m += 0.5 * (double(x[k]) + y[k]);
    }
    return m > 0 ? d / m : 0.0;
  };
  for (int p = 0; p < pairs; ++p) {
    Vec3 wi = sample_uniform_hemisphere({U(rng), U(rng)}), wo;
    const float alpha = 2 * kPi * U(rng), ca = std::cos(alpha), sa = std::sin(alpha);
    if (p % 2 == 0) {
      wo = sample_uniform_hemisphere({U(rng), U(rng)});
    } else {
      BrdfSample s = brdf.sample(wi, {U(rng), U(rng)});
      if (!(s.pdf > 0) || !(s.wo.z > 0)) continue;
      wo = s.wo;
    }
    const Vec3 hi = rotate(wi, -1.f, 0.f), ho = rotate(wo, -1.f, 0.f);
    const Vec3 ri = rotate(wi, ca, sa), ro = rotate(wo, ca, sa);
    if (!brdf.has_data(wi, wo) || !brdf.has_data(hi, ho) || !brdf.has_data(ri, ro)) continue;
    values(wi, wo, a);
    values(hi, ho, b);
    values(ri, ro, r);
    if (std::none_of(a.begin(), a.end(), [](float v) { return v > 0; })) continue;
    sum_h += rel(a, b);
    sum_r += rel(a, r);
    ++n;
  }
  out.pairs = n;
  out.half_turn = n ? sum_h / n : 0.0;
  out.rotation = n ? sum_r / n : 0.0;
  return out;
}

GridSpec isotropic_grid(const GridSpec& grid) {
  GridSpec g = grid;
  g.phi_h.n = 1;
  g.g_phi.n = 1;
  return g;
}

GridSpec full_circle(const GridSpec& grid) {
  GridSpec g = grid;
  const double period = double(grid.phi_h.hi) - grid.phi_h.lo;
  const int k = std::max(1, int(std::lround(2 * kPiD / period)));  // periods in the circle
  g.phi_h.lo = 0.f;
  g.phi_h.hi = float(2 * kPiD);
  g.phi_h.n = grid.phi_h.n * k;
  if (grid.g_phi.n > 1) {
    g.g_phi.hi = float(2 * kPiD);
    g.g_phi.n = grid.g_phi.n * 2;
  }
  return g;
}

}  // namespace facet::compress
