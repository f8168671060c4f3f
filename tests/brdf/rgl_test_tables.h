// Test-only RGL tables filled with random values (positive densities, smooth enough to be
// sampled), on deliberately small and uneven grids, with θi not reaching 0 or π/2 so that
// queries beyond the ends of every table exercise the clamping.
#pragma once

#include <cmath>
#include <random>

#include "brdf/rgl/rgl_tables.h"
#include "brdf/vec.h"

namespace facet::test {

struct RandomTablesSpec {
  bool rgb = false;
  int n_phi = 4;        ///< isotropic if ≤ 2
  int reduction = 1;    ///< anisotropic φi span 2π/reduction, starting at −π
  int n_theta = 3;
  float theta_lo = 0.15f, theta_hi = 1.25f;
  uint32_t ndf_w = 7, ndf_h = 5, vndf_w = 6, vndf_h = 5, n = 5;
  std::vector<float> wavelengths{400.f, 480.f, 550.f, 620.f, 700.f};
};

inline RglTables random_rgl_tables(const RandomTablesSpec& s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uni = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); };
  RglTables t;
  t.description = "random test tables";
  t.rgb = s.rgb;
  for (int k = 0; k < s.n_theta; ++k)
    t.theta_i.push_back(s.n_theta == 1 ? s.theta_lo
                                       : s.theta_lo + (s.theta_hi - s.theta_lo) * k / (s.n_theta - 1));
  if (s.n_phi == 1) t.phi_i = {0.f};
  else if (s.n_phi == 2) t.phi_i = {-0.3f, 0.4f};
  else
    for (int a = 0; a < s.n_phi; ++a)
      t.phi_i.push_back(-kPi + 2.f * kPi / s.reduction * a / (s.n_phi - 1));
  const size_t slices = t.phi_i.size() * t.theta_i.size();
  t.ndf_w = s.ndf_w, t.ndf_h = s.ndf_h, t.sigma_w = s.ndf_h, t.sigma_h = s.ndf_w;
  for (size_t i = 0; i < size_t(s.ndf_w) * s.ndf_h; ++i) t.ndf.push_back(uni(0.5f, 2.f));
  for (size_t i = 0; i < size_t(s.ndf_w) * s.ndf_h; ++i) t.sigma.push_back(uni(0.3f, 1.f));
  t.vndf_w = s.vndf_w, t.vndf_h = s.vndf_h;
  // VNDF tables carry the square map's Jacobian 2π²·u·sin θ(u) (zero at the pole, u = 0), as
  // acquired ones do; without it the solid-angle pdf would diverge like u⁻³ at the pole.
  for (size_t i = 0; i < slices * s.vndf_w * s.vndf_h; ++i) {
    float u = float(i % s.vndf_w) / float(s.vndf_w - 1);
    t.vndf.push_back(uni(0.05f, 1.f) * 2.f * kPi * kPi * u * std::sin(u * u * 0.5f * kPi));
  }
  t.n = s.n;
  for (size_t i = 0; i < slices * s.n * s.n; ++i) t.luminance.push_back(uni(0.05f, 1.f));
  if (!s.rgb) t.wavelengths = s.wavelengths;
  t.file_band_count = uint32_t(t.n_bands());
  for (size_t i = 0; i < slices * t.n_bands() * s.n * s.n; ++i)
    t.values.push_back(s.rgb ? uni(-0.2f, 1.f) : uni(0.f, 1.f));
  // φ = −π and φ = π (the first and last rows of every square table) are the same
  // directions, and so is every node of the pole column u = 0: make the tables agree there,
  // as acquired ones do, so the BRDF and its pdf are continuous on the sphere.
  auto periodic = [](std::vector<float>& v, uint32_t w, uint32_t h) {
    for (size_t s0 = 0; s0 < v.size(); s0 += size_t(w) * h) {
      float* d = v.data() + s0;
      for (uint32_t x = 0; x < w; ++x) d[size_t(h - 1) * w + x] = d[x];
      for (uint32_t y = 1; y < h; ++y) d[size_t(y) * w] = d[0];
    }
  };
  periodic(t.ndf, t.ndf_w, t.ndf_h);
  periodic(t.sigma, t.sigma_w, t.sigma_h);
  periodic(t.vndf, t.vndf_w, t.vndf_h);
  periodic(t.luminance, t.n, t.n);
  periodic(t.values, t.n, t.n);
  return t;
}

}  // namespace facet::test
