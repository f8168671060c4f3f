// Energy conservation of every analytic model: directional albedo ≤ 1 (+ 3 standard errors of
// the Monte-Carlo estimate) over wavelengths, incidences and roughnesses, and a white furnace:
// a perfect conductor (F = 1) has exactly the single-scattering albedo of its microfacet
// model, which an independent quadrature over half vectors gives.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/model_registry.h"
#include "brdf/util/error.h"
#include "support/chi2.h"

using namespace facet;

namespace {

BrdfPtr model(const std::string& name, std::vector<std::string> kv = {}) {
  return make_model(name, ModelParams::parse(kv, "test"));
}

// E(wi) = ∫ fr(wi, wo) cos θo dωo written over half vectors: wo = reflect(wi, h),
// dωo = 4 (wi·h) dωh. Uses eval() only (not the sampler or the pdf); θh = (π/2)·t² grid.
double albedo_quadrature(const Brdf& m, const Vec3& wi, float lambda, int nt = 1500, int np = 600) {
  double sum = 0;
  for (int i = 0; i < nt; ++i) {
    double t = (i + 0.5) / nt, th = kPiD / 2 * t * t, dth = kPiD * t / nt;
    for (int j = 0; j < np; ++j) {
      double ph = 2 * kPiD * (j + 0.5) / np;
      Vec3 h = spherical_direction(float(th), float(ph));
      float c = dot(wi, h);
      if (c <= 0) continue;
      Vec3 wo = normalize(reflect(wi, h));
      if (wo.z <= 0) continue;
      sum += eval_at(m, wi, wo, lambda) * wo.z * 4 * c * std::sin(th) * dth * (2 * kPiD / np);
    }
  }
  return sum;
}

}  // namespace

TEST_CASE("Directional albedo <= 1 for every model, wavelength, incidence and roughness") {
  std::vector<std::pair<std::string, std::vector<std::string>>> models;
  for (const char* name : {"ggx_conductor", "beckmann_conductor"})
    for (const char* metal : {"metal=gold", "metal=silver", "metal=copper", "metal=aluminium",
                              "metal=perfect"})
      for (const char* a : {"alpha=0.05", "alpha=0.3", "alpha=1"})
        models.push_back({name, {metal, a, "alpha_y=0.15"}});
  for (const char* name : {"ggx_dielectric", "beckmann_dielectric"})
    for (const char* a : {"alpha=0.05", "alpha=0.3", "alpha=1"})
      models.push_back({name, {a, "ior=1.7", "cauchy_b=0.01"}});
  models.push_back({"lambertian", {"albedo=1"}});
  for (const char* a : {"alpha=0.05", "alpha=0.3", "alpha=1"}) models.push_back({"plastic", {a, "albedo=1"}});
  for (const auto& [name, kv] : models) {
    auto m = model(name, kv);
    double worst = 0;
    for (float th : {0.f, 30.f, 60.f, 80.f, 89.f})
      for (float phi : {0.f, 1.1f})
        for (float l : {360.f, 420.f, 480.f, 550.f, 620.f, 700.f, 850.f, 1000.f}) {
          Vec3 wi = spherical_direction(th * kPi / 180, phi);
          auto a = test::directional_albedo(*m, wi, l, 4000);
          INFO(m->describe() << " theta " << th << " lambda " << l << ": " << a.mean << " +- "
                             << a.std_error);
          REQUIRE(std::isfinite(a.mean));
          REQUIRE(a.mean <= 1 + 3 * a.std_error + 1e-6);
          worst = std::max(worst, a.mean);
        }
    // Not vacuous: the perfect conductor / white Lambertian come close to 1.
    if (kv.size() > 0 && (kv[0] == "metal=perfect" && kv[1] == "alpha=0.05")) CHECK(worst > 0.97);
    if (name == "lambertian") CHECK(worst == Approx(1.0).epsilon(1e-6));
    // A white base under a smooth coat loses only the coat's single-scattering deficit.
    if (name == "plastic" && kv[0] == "alpha=0.05") CHECK(worst > 0.9);
  }
}

TEST_CASE("Morpho: albedo <= 1 at every wavelength, incidence and azimuth, base included") {
  // The bundled material, and one with the brightest allowed base (0.9) to stress the
  // (1 − Es) weighting of the diffuse term.
  for (auto kv : {std::vector<std::string>{}, std::vector<std::string>{"base_albedo=0.9"}}) {
    auto m = model("morpho", kv);
    double worst = 0;
    for (float th : {0.f, 30.f, 60.f, 85.f})
      for (float phi : {0.f, kPi / 4, kPi / 2})
        for (float l = 360; l <= 1000; l += 80) {
          Vec3 wi = spherical_direction(th * kPi / 180, phi);
          auto a = test::directional_albedo(*m, wi, l, 2500);
          INFO("base " << (kv.empty() ? "default" : kv[0]) << " theta " << th << " phi " << phi
                       << " lambda " << l << ": " << a.mean << " +- " << a.std_error);
          REQUIRE(std::isfinite(a.mean));
          REQUIRE(a.mean <= 1 + 3 * a.std_error + 1e-6);
          worst = std::max(worst, a.mean);
        }
    CHECK(worst > 0.5);  // the blue peak reflects most of the light near normal incidence
  }
}

TEST_CASE("White furnace: perfect conductor has the single-scattering albedo") {
  // F = 1, so the albedo is ∫ D G2/(4 cos θi) dωo < 1: energy lost to the missing multiple
  // scattering and to mirror directions below the horizon. Reference: quadrature over half
  // vectors (1500 × 600 points; halving the grid moves it by < 2e-4). Monte-Carlo with the
  // sampler must agree within 4 standard errors + 1e-3 for the quadrature.
  // Known closed form: GGX α = 1 at normal incidence has D = 1/π and G2 = cos 2θh / cos²θh,
  // so E = ∫₀^{π/4} 2 tan θh cos 2θh dθh = 1 − ln 2 = 0.306853.
  // Measured (quadrature, φi = 0.4): GGX α = 0.05: 0.9973 / 0.9927 / 0.9026 at θi = 0/60/85°;
  // α = 0.3: 0.8774 / 0.8217 / 0.8983; α = 1: 0.3069 / 0.4507 / 0.7801. Beckmann α = 0.05:
  // 1.0000 / 1.0000 / 0.9390; α = 0.3: 0.9997 / 0.9233 / 0.9473; α = 1: 0.4616 / 0.7666 / 0.9587.
  for (const char* name : {"ggx_conductor", "beckmann_conductor"})
    for (float a : {0.05f, 0.3f, 1.0f})
      for (float th : {0.f, 60.f, 85.f}) {
        auto m = model(name, {"metal=perfect", str("alpha=", a)});
        Vec3 wi = spherical_direction(th * kPi / 180, 0.4f);
        double ref = albedo_quadrature(*m, wi, 550);
        auto mc = test::directional_albedo(*m, wi, 550, 50000);
        INFO(name << " alpha " << a << " theta " << th << ": quadrature " << ref << ", MC "
                  << mc.mean << " +- " << mc.std_error);
        CHECK(std::abs(mc.mean - ref) < 4 * mc.std_error + 1e-3);
        CHECK(ref <= 1 + 1e-3);
        if (a == 0.05f && th == 0.f) CHECK(ref > 0.99);
        if (a == 1.0f && th == 0.f) CHECK(ref < 0.5);  // a rough lobe loses much energy
        if (a == 1.0f && th == 0.f && std::string(name) == "ggx_conductor") {
          CHECK(ref == Approx(1 - std::log(2.0)).margin(2e-4));
          CHECK(std::abs(mc.mean - (1 - std::log(2.0))) < 4 * mc.std_error + 1e-4);
        }
      }
}
