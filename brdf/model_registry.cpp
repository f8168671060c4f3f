// The table of analytic models (see model_registry.h): names, one-line summaries with the
// parameters and their defaults, and construction from ModelParams.
#include "brdf/model_registry.h"

#include "brdf/analytic/glossy.h"
#include "brdf/analytic/lambertian.h"
#include "brdf/analytic/microfacet_brdf.h"
#include "brdf/analytic/morpho.h"
#include "brdf/analytic/plastic.h"
#include "brdf/analytic/tilted_conductor.h"
#include "brdf/util/error.h"

namespace facet {

namespace {

const char* kRoughness = "alpha=0.1 (or alpha_x=, alpha_y=; x = tangent), two_sided=0";

// alpha sets both; alpha_x / alpha_y override one axis each.
void roughness(const ModelParams& p, float& ax, float& ay, float default_alpha = 0.1f) {
  float a = p.get_float("alpha", default_alpha);
  ax = p.get_float("alpha_x", a);
  ay = p.get_float("alpha_y", a);
  for (float v : {ax, ay})
    if (!(v >= 1e-3f && v <= 4.f))
      fail(p.context(), ": roughness alpha must lie in [0.001, 4], got ", v);
}

FresnelSpec conductor(const ModelParams& p) {
  FresnelSpec f;
  bool has_eta = p.has("eta") || p.has("k");
  std::string metal = p.get_string("metal", has_eta ? "" : "gold");
  if (has_eta) {
    if (!metal.empty()) fail(p.context(), ": give either metal= or eta=/k=, not both");
    float eta = p.get_float("eta", 1.f), k = p.get_float("k", 0.f);
    if (!(eta > 0 && k >= 0)) fail(p.context(), ": need eta > 0 and k >= 0, got ", eta, ", ", k);
    f.kind = FresnelSpec::Kind::Conductor;
    f.conductor = {SpectrumTable::constant(eta), SpectrumTable::constant(k)};
    f.name = str("eta=", eta, " k=", k);
  } else if (metal == "perfect") {
    f.kind = FresnelSpec::Kind::Perfect;
    f.name = "perfect mirror (F=1)";
  } else {
    f.kind = FresnelSpec::Kind::Conductor;
    f.conductor = metal_ior(metal);
    f.name = metal;
  }
  return f;
}

FresnelSpec dielectric(const ModelParams& p) {
  FresnelSpec f;
  f.kind = FresnelSpec::Kind::Dielectric;
  f.cauchy_a = p.get_float("ior", 1.5f);
  f.cauchy_b = p.get_float("cauchy_b", 0.f);
  if (!(f.cauchy_a > 0)) fail(p.context(), ": ior must be positive, got ", f.cauchy_a);
  f.name = f.cauchy_b == 0.f ? str("ior=", f.cauchy_a)
                             : str("ior=", f.cauchy_a, "+", f.cauchy_b, "/lambda_um^2");
  return f;
}

BrdfPtr microfacet(NdfKind kind, bool is_conductor, const ModelParams& p) {
  float ax, ay;
  roughness(p, ax, ay);
  FresnelSpec f = is_conductor ? conductor(p) : dielectric(p);
  return std::make_shared<MicrofacetBrdf>(kind, ax, ay, f, p.get_int("two_sided", 0) != 0);
}

// albedo=a (constant) or albedo=a,b,.. with wavelengths=l1,l2,.. (a spectrum).
SpectrumTable albedo_table(const ModelParams& p, float default_albedo = 0.5f) {
  auto albedo = p.get_floats("albedo", {default_albedo});
  auto lambda = p.get_floats("wavelengths", {});
  return albedo.size() == 1 && lambda.empty() ? SpectrumTable::constant(albedo[0]) : SpectrumTable(lambda, albedo);
}

}  // namespace

std::vector<ModelInfo> list_models() {
  std::string metals = "metal=gold|silver|copper|aluminium|perfect (or eta=, k= constants), ";
  std::string glass = "ior=1.5 (Cauchy a), cauchy_b=0 (um^2), ";
  return {
      {"lambertian", "ideal diffuse; albedo=0.5 (or albedo=a,b,.. with wavelengths=l1,l2,..), two_sided=0"},
      {"ggx_conductor", "anisotropic GGX metal, height-correlated Smith; " + metals + kRoughness},
      {"beckmann_conductor", "anisotropic Beckmann metal, height-correlated Smith; " + metals + kRoughness},
      {"ggx_dielectric", "reflection-only rough dielectric interface, GGX; " + glass + kRoughness},
      {"beckmann_dielectric", "reflection-only rough dielectric interface, Beckmann; " + glass + kRoughness},
      {"plastic", "diffuse base under a smooth GGX dielectric coat; ior=1.5, albedo=0.5 (or albedo=a,b,.. with "
                  "wavelengths=l1,l2,..), alpha=0.05 (or alpha_x=, alpha_y=), two_sided=0"},
      {"morpho", "Morpho-like iridescent blue (chitin/air multilayer on ridges over a melanin base); "
                 "layers=6, chitin_nm=80, air_nm=115, n_chitin=1.56, alpha_x=0.08, alpha_y=0.25, "
                 "lamella_width_nm=1500, ridge_ratio=0.6, base_albedo=0.04, two_sided=0"},
      {"glossy", "glossy dielectric (paint, phenolic, acrylic): GGX coat whose roughness falls toward grazing, "
                 "alpha*cos(theta_d)^narrowing_exp, over a diffuse base; ior=1.5, alpha=0.05, narrowing_exp=0.5, "
                 "albedo=0.8 (or albedo=a,b,.. with wavelengths=l1,l2,..), two_sided=0"},
      {"tilted_conductor", "GGX metal with facets tilted toward +x (sawtooth finish; no phi -> phi+pi symmetry: "
                           "measure with --reduction 1); tilt_deg=15, " + metals + "alpha=0.15 (or alpha_x=, alpha_y=), two_sided=0"},
  };
}

BrdfPtr make_model(const std::string& name, const ModelParams& p) {
  BrdfPtr model;
  if (name == "lambertian") {
    model = std::make_shared<Lambertian>(albedo_table(p), p.get_int("two_sided", 0) != 0);
  } else if (name == "ggx_conductor") {
    model = microfacet(NdfKind::Ggx, true, p);
  } else if (name == "beckmann_conductor") {
    model = microfacet(NdfKind::Beckmann, true, p);
  } else if (name == "ggx_dielectric") {
    model = microfacet(NdfKind::Ggx, false, p);
  } else if (name == "beckmann_dielectric") {
    model = microfacet(NdfKind::Beckmann, false, p);
  } else if (name == "plastic") {
    float ax, ay;
    roughness(p, ax, ay, 0.05f);
    model = std::make_shared<PlasticBrdf>(p.get_float("ior", 1.5f), ax, ay, albedo_table(p),
                                          p.get_int("two_sided", 0) != 0);
  } else if (name == "glossy") {
    model = std::make_shared<GlossyBrdf>(p.get_float("ior", 1.5f), p.get_float("alpha", 0.05f),
                                         p.get_float("narrowing_exp", 0.5f),
                                         albedo_table(p, 0.8f), p.get_int("two_sided", 0) != 0);
  } else if (name == "tilted_conductor") {
    float ax, ay;
    roughness(p, ax, ay, 0.15f);
    model = std::make_shared<TiltedConductorBrdf>(ax, ay, p.get_float("tilt_deg", 15.f), conductor(p),
                                                  p.get_int("two_sided", 0) != 0);
  } else if (name == "morpho") {
    model = std::make_shared<MorphoBrdf>(MorphoParams::from(p));
  } else {
    std::string names;
    for (const auto& m : list_models()) names += " " + m.name;
    fail("unknown model '", name, "'; known models:", names);
  }
  p.check_unused("model '" + name + "'");
  return model;
}

}  // namespace facet
