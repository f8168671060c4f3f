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
  double num_h = 0, den_h = 0, num_r = 0, den_r = 0;
  auto add = [&](const std::vector<float>& x, const std::vector<float>& y, double c2, double& num, double& den) {
    for (size_t k = 0; k < nb; ++k) {
      if (!std::isfinite(x[k]) || !std::isfinite(y[k])) continue;
      const double d = double(x[k]) - y[k], m = 0.5 * (double(x[k]) + y[k]);
      num += c2 * d * d;
      den += c2 * m * m;
    }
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
    const double c2 = double(wi.z) * wo.z * wi.z * wo.z;
    add(a, b, c2, num_h, den_h);
    add(a, r, c2, num_r, den_r);
    out.pairs += std::any_of(a.begin(), a.end(), [](float v) { return v != 0; });
  }
  out.half_turn = den_h > 0 ? std::sqrt(num_h / den_h) : 0.0;
  out.rotation = den_r > 0 ? std::sqrt(num_r / den_r) : 0.0;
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
