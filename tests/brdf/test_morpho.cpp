// The Morpho-like structural-colour model: the transfer-matrix multilayer against closed
// forms, the blue peak and its shift with angle, anisotropy, the effects the factored model
// cannot represent (λ-dependent lobe width, azimuth-dependent ridge shadowing, a diffuse term
// that depends on both directions), and its NDF.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/analytic/fresnel.h"
#include "brdf/analytic/morpho.h"
#include "brdf/analytic/multilayer.h"
#include "brdf/angles.h"
#include "brdf/model_registry.h"

using namespace facet;

namespace {

// Wavelength (1 nm steps over 300–1000 nm) of the largest fr in the mirror configuration
// with incidence θ in the plane across the ridges (y–z).
float peak_wavelength(const Brdf& m, float theta_deg) {
  float t = theta_deg * kPi / 180;
  Vec3 wi{0, std::sin(t), std::cos(t)}, wo{0, -std::sin(t), std::cos(t)};
  float best = -1, at = 0;
  for (float l = 300; l <= 1000; l += 1) {
    float f = eval_at(m, wi, wo, l);
    if (f > best) {
      best = f;
      at = l;
    }
  }
  return at;
}

}  // namespace

TEST_CASE("Thin-film stack: bare substrate and a quarter-wave layer match closed forms") {
  // No layers: plain Fresnel of the substrate.
  ThinFilmStack bare(1.0, {}, 1.56);
  for (double c : {1.0, 0.7, 0.3, 0.05})
    CHECK(bare.reflectance(c, 500) == Approx(fresnel_dielectric(c, 1.56)).epsilon(1e-12));
  // One quarter-wave layer n1 on ns at normal incidence, at its design wavelength:
  // R = ((n0 ns − n1²)/(n0 ns + n1²))² (Born & Wolf §1.6.4).
  double n1 = 1.38, ns = 1.52, l0 = 550, d = l0 / (4 * n1);
  ThinFilmStack qw(1.0, {{n1, d}}, ns);
  double r = (ns - n1 * n1) / (ns + n1 * n1);
  CHECK(qw.reflectance(1.0, l0) == Approx(r * r).epsilon(1e-10));
  // A half-wave layer is absent at its design wavelength.
  ThinFilmStack hw(1.0, {{n1, 2 * d}}, ns);
  CHECK(hw.reflectance(1.0, l0) == Approx(fresnel_dielectric(1.0, ns)).epsilon(1e-10));
  // Grazing incidence reflects everything; the result stays in [0, 1].
  CHECK(qw.reflectance(0.0, l0) == Approx(1.0).epsilon(1e-6));
  // The fast real-arithmetic path equals the general complex one (double rounding only).
  ThinFilmStack stack(1.0, {{1.56, 80}, {1.0, 115}, {1.56, 80}, {1.0, 115}, {1.56, 80}}, 1.56);
  for (double c : {1.0, 0.8, 0.4, 0.1, 0.001})
    for (double l : {360.0, 455.0, 610.0, 990.0})
      CHECK(stack.reflectance(c, l) == Approx(stack.reflectance_complex(c, l)).margin(1e-12));
  // An absorbing film (complex path) thick enough that nothing returns from below
  // (exp(−4πkd/λ) < 1e-20) reflects like the bulk absorber: the conductor Fresnel formula.
  ThinFilmStack thick(1.0, {{{1.56, 0.05}, 50000}}, 1.0);
  for (double c : {1.0, 0.5, 0.1})
    CHECK(thick.reflectance(c, 500) == Approx(fresnel_conductor(c, 1.56, 0.05)).epsilon(1e-9));
}

TEST_CASE("Morpho: blue peak near normal incidence that shifts to shorter wavelengths") {
  auto m = make_model("morpho", {});
  float p0 = peak_wavelength(*m, 0), p45 = peak_wavelength(*m, 45);
  INFO("peak at 0 deg: " << p0 << " nm, at 45 deg: " << p45 << " nm");
  CHECK(p0 >= 430);
  CHECK(p0 <= 490);
  // Bragg: λ ∝ Σ n d cos θ; at 45° on the lamella cos θ falls to 0.89 (chitin) and 0.71
  // (air), so the peak moves by ~20%: demand at least 40 nm.
  CHECK(p45 < p0 - 40);
  // The layer reflectance itself peaks at the first-order Bragg wavelength
  // 2 (1.56·80 + 115) = 479.6 nm at normal incidence (finite stack: within 10 nm).
  const auto& mb = dynamic_cast<const MorphoBrdf&>(*m);
  float best = 0, at = 0;
  for (float l = 400; l <= 560; l += 0.5f) {
    float r = float(mb.layer_reflectance(1.0, l));
    if (r > best) best = r, at = l;
  }
  CHECK(std::abs(at - 479.6f) < 10);
  CHECK(best > 0.9);
  // Red light is mostly not reflected by the stack at normal incidence: beyond the stop band
  // (≈ 420–590 nm for the 1.56/1 contrast) only side lobes remain (measured mean 0.18).
  double red = 0;
  for (int l = 600; l <= 700; ++l) red += mb.layer_reflectance(1.0, l) / 101;
  CHECK(red < 0.25);
}

TEST_CASE("Morpho is anisotropic: rotating both directions by 90 degrees changes fr") {
  auto m = make_model("morpho", {});
  Vec3 wi = spherical_direction(0.6f, 0.3f), wo = spherical_direction(0.5f, 0.3f + kPi + 0.4f);
  for (float l : {450.f, 550.f}) {
    float a = eval_at(*m, wi, wo, l);
    float b = eval_at(*m, rotate_z(wi, kPi / 2), rotate_z(wo, kPi / 2), l);
    INFO("lambda " << l << ": " << a << " vs " << b);
    CHECK(std::abs(a - b) > 0.1f * std::max(a, b));
  }
  // ... while the model's mirror symmetries (x → −x, y → −y) hold exactly.
  Vec3 mx_i{-wi.x, wi.y, wi.z}, mx_o{-wo.x, wo.y, wo.z};
  CHECK(eval_at(*m, mx_i, mx_o, 450) == Approx(eval_at(*m, wi, wo, 450)).epsilon(1e-5));
}

TEST_CASE("Morpho: lobe width grows with wavelength (diffraction)") {
  // Two configurations with the same angle on the lamella (wi·h = cos 10°), so the
  // multilayer factor R is identical: h along the normal, and h tilted 20° across the
  // ridges. Their ratio is the NDF ratio (times λ-independent G and V factors); a wider lobe
  // at longer λ makes the tilted one relatively brighter.
  const auto& m = dynamic_cast<const MorphoBrdf&>(*make_model("morpho", {}));
  auto pair_about = [](float tilt, Vec3& wi, Vec3& wo) {
    Vec3 h{0, std::sin(tilt), std::cos(tilt)};
    Vec3 t{0, std::cos(tilt), -std::sin(tilt)};  // in the y–z plane, ⟂ h
    float a = 10 * kPi / 180;
    wi = h * std::cos(a) + t * std::sin(a);
    wo = reflect(wi, h);
  };
  Vec3 wi0, wo0, wi1, wo1;
  pair_about(0, wi0, wo0);
  pair_about(20 * kPi / 180, wi1, wo1);
  auto ratio = [&](float l) { return m.specular(wi1, wo1, l) / m.specular(wi0, wo0, l); };
  CHECK(m.alpha_y_at(700) > m.alpha_y_at(450));
  INFO("tilted/normal lobe ratio at 450 nm " << ratio(450) << ", at 700 nm " << ratio(700));
  CHECK(ratio(700) > 1.2f * ratio(450));
}

TEST_CASE("Morpho: ridge shadowing depends on azimuth, not only on elevation") {
  // Same elevation (70°), mirror pairs along the ridges (x–z plane) and across (y–z):
  // ridge_ratio = 0.6 against 0 leaves the first unchanged and darkens the second.
  MorphoParams with, without;
  without.ridge_ratio = 0;
  MorphoBrdf a(with), b(without);
  float t = 70 * kPi / 180;
  Vec3 along_i{std::sin(t), 0, std::cos(t)}, along_o{-std::sin(t), 0, std::cos(t)};
  Vec3 across_i{0, std::sin(t), std::cos(t)}, across_o{0, -std::sin(t), std::cos(t)};
  float r_along = a.specular(along_i, along_o, 450) / b.specular(along_i, along_o, 450);
  float r_across = a.specular(across_i, across_o, 450) / b.specular(across_i, across_o, 450);
  CHECK(r_along == Approx(1.0f).epsilon(1e-6));
  // V = cos θ / (cos θ + 0.6 |sin θ|) for each direction, squared: 0.142 at 70°.
  float v = std::cos(t) / (std::cos(t) + 0.6f * std::sin(t));
  CHECK(r_across == Approx(v * v).epsilon(1e-4));
}

TEST_CASE("Morpho: the diffuse base is weighted by what the layer does not reflect") {
  const auto& m = dynamic_cast<const MorphoBrdf&>(*make_model("morpho", {}));
  // Far from the lobe the BRDF is the base term ρb/π (1 − Es(wi))(1 − Es(wo)): it depends on
  // both directions (a constant ρd cannot fit it) and is darker where the layer reflects.
  Vec3 wi{0, 0, 1};
  Vec3 wo = spherical_direction(1.2f, 0.f);  // 69° along the ridges: far off the lobe
  float blue = eval_at(m, wi, wo, 460) - m.specular(wi, wo, 460);
  float expect = m.base_albedo(460) / kPi * (1 - m.layer_albedo(wi, 460)) * (1 - m.layer_albedo(wo, 460));
  CHECK(blue == Approx(expect).epsilon(1e-4));
  CHECK(m.layer_albedo(wi, 460) > 0.5f);   // the blue is mostly reflected by the layers
  CHECK(m.layer_albedo(wi, 700) < 0.1f);   // the red mostly reaches the base
  CHECK(m.base_albedo(700) > m.base_albedo(450));  // melanin absorbs less in the red
}

TEST_CASE("Morpho: NDF is the normalised, lambda-independent ridge-normal distribution") {
  auto m = make_model("morpho", {});
  // ∫ D cos θh dωh = 1 (θ = (π/2)·t² midpoint grid, error < 1e-4 for these widths).
  double sum = 0;
  const int nt = 1200, np = 360;
  for (int i = 0; i < nt; ++i) {
    double t = (i + 0.5) / nt, th = kPiD / 2 * t * t, dth = kPiD * t / nt;
    for (int j = 0; j < np; ++j) {
      Vec3 h = spherical_direction(float(th), float(2 * kPiD * (j + 0.5) / np));
      sum += *m->ndf(h) * h.z * std::sin(th) * dth * (2 * kPiD / np);
    }
  }
  CHECK(sum == Approx(1.0).epsilon(1e-3));
  // GGX (0.08, 0.25) at the pole: 1/(π αx αy).
  CHECK(*m->ndf(Vec3{0, 0, 1}) == Approx(1 / (kPi * 0.08 * 0.25)).epsilon(1e-5));
}
