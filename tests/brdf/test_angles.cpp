// Rusinkiewicz half/difference transform: round trips over the whole domain, the poles
// (θh = 0, θd = 0) and near-antipodal pairs (θd → π/2); RGL square maps invert each other.
#include <catch2/catch.hpp>

#include <random>

#include "brdf/angles.h"
#include "brdf/sampling.h"

using namespace facet;

static float angle_between(const Vec3& a, const Vec3& b) {
  return 2.f * std::asin(std::min(1.f, 0.5f * length(a - b)));
}

TEST_CASE("Rusinkiewicz round trip over random upper-hemisphere pairs") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 20000; ++i) {
    Vec3 wi = sample_uniform_hemisphere({u(rng), u(rng)});
    Vec3 wo = sample_uniform_hemisphere({u(rng), u(rng)});
    HalfDiff a = dirs_to_half_diff(wi, wo);
    REQUIRE(a.theta_h >= 0.f);
    REQUIRE(a.theta_h <= kPi / 2 + 1e-5f);
    REQUIRE(a.theta_d <= kPi / 2 + 1e-5f);
    Vec3 wi2, wo2;
    half_diff_to_dirs(a, wi2, wo2);
    // float precision: a few 1e-6 rad per rotation, amplified near θd = π/2 by the reflection
    REQUIRE(angle_between(wi, wi2) < 2e-5f);
    REQUIRE(angle_between(wo, wo2) < 1e-3f);
  }
}

TEST_CASE("Rusinkiewicz at the poles and near-antipodal pairs") {
  // Mirror pair at normal incidence: θh = θd = 0 (φ's undefined but the pair reproduces).
  Vec3 n{0, 0, 1};
  HalfDiff a = dirs_to_half_diff(n, n);
  CHECK(a.theta_h == Approx(0).margin(1e-6));
  CHECK(a.theta_d == Approx(0).margin(1e-6));
  Vec3 wi, wo;
  half_diff_to_dirs(a, wi, wo);
  CHECK(angle_between(wi, n) < 1e-5f);
  CHECK(angle_between(wo, n) < 1e-5f);

  // Specular pair: θd = θi, θh = 0.
  Vec3 w1 = spherical_direction(0.7f, 0.3f), w2 = spherical_direction(0.7f, 0.3f + kPi);
  a = dirs_to_half_diff(w1, w2);
  CHECK(a.theta_h == Approx(0).margin(1e-5));
  CHECK(a.theta_d == Approx(0.7).epsilon(1e-5));

  // Grazing, nearly opposite directions: θd close to π/2 and finite everything.
  Vec3 g1 = spherical_direction(1.5707f, 0.f), g2 = spherical_direction(1.5707f, kPi - 1e-3f);
  a = dirs_to_half_diff(g1, g2);
  CHECK(std::isfinite(a.theta_h));
  CHECK(std::isfinite(a.phi_d));
  CHECK(a.theta_d > 1.5f);
  half_diff_to_dirs(a, wi, wo);
  CHECK(angle_between(wi, g1) < 1e-4f);

  // Exactly opposite: h is undefined; the transform must stay finite.
  a = dirs_to_half_diff(Vec3{1, 0, 0}, Vec3{-1, 0, 0});
  CHECK(std::isfinite(a.theta_h + a.phi_h + a.theta_d + a.phi_d));
}

TEST_CASE("Retro-reflection has θd = 0 and θh = θ") {
  Vec3 w = spherical_direction(1.1f, -2.f);
  HalfDiff a = dirs_to_half_diff(w, w);
  CHECK(a.theta_d == Approx(0).margin(1e-3));
  CHECK(a.theta_h == Approx(1.1).epsilon(1e-5));
  CHECK(a.phi_h == Approx(-2.0).epsilon(1e-5));
}

TEST_CASE("RGL square maps invert each other") {
  for (float u = 0; u <= 1.f; u += 0.01f) {
    CHECK(rgl_theta_to_u(rgl_u_to_theta(u)) == Approx(u).margin(1e-6));
    CHECK(rgl_phi_to_u(rgl_u_to_phi(u)) == Approx(u).margin(1e-6));
  }
  CHECK(rgl_u_to_theta(1.f) == Approx(kPi / 2));
  CHECK(rgl_u_to_phi(0.f) == Approx(-kPi));
}
