// The half-turn symmetry of a BRDF, measured (see symmetry.h).
#include "compress/symmetry.h"

#include <cmath>
#include <random>
#include <vector>

#include "brdf/sampling.h"

namespace facet::compress {

HalfTurnSymmetry measure_half_turn_symmetry(const Brdf& brdf, std::span<const float> wavelengths, int pairs,
                                            uint64_t seed) {
  const auto own = brdf.bands();
  const bool native = !own.empty() && own.size() == wavelengths.size() &&
                      std::equal(own.begin(), own.end(), wavelengths.begin());
  const size_t nb = native ? own.size() : wavelengths.size();
  std::vector<float> a(nb), b(nb);
  auto values = [&](const Vec3& wi, const Vec3& wo, std::vector<float>& out) {
    if (native) brdf.eval_bands(wi, wo, out);
    else brdf.eval(wi, wo, wavelengths, out);
  };
  auto half_turn = [](const Vec3& w) { return Vec3{-w.x, -w.y, w.z}; };
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.f, 0.99999994f);
  HalfTurnSymmetry out;
  double num = 0, den = 0;
  for (int p = 0; p < pairs; ++p) {
    Vec3 wi = sample_uniform_hemisphere({U(rng), U(rng)}), wo;
    if (p % 2 == 0) {
      wo = sample_uniform_hemisphere({U(rng), U(rng)});
    } else {
      BrdfSample s = brdf.sample(wi, {U(rng), U(rng)});
      if (!(s.pdf > 0) || !(s.wo.z > 0)) continue;
      wo = s.wo;
    }
    if (!brdf.has_data(wi, wo) || !brdf.has_data(half_turn(wi), half_turn(wo))) continue;
    values(wi, wo, a);
    values(half_turn(wi), half_turn(wo), b);
    const double c2 = double(wi.z) * wo.z * wi.z * wo.z;
    bool any = false;
    for (size_t k = 0; k < nb; ++k) {
      if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
      const double d = double(a[k]) - b[k], m = 0.5 * (double(a[k]) + b[k]);
      num += c2 * d * d;
      den += c2 * m * m;
      any = any || m != 0;
    }
    out.pairs += any;
  }
  out.asymmetry = den > 0 ? std::sqrt(num / den) : 0.0;
  return out;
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
