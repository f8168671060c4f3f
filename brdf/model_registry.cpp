// The table of analytic models (see model_registry.h).
#include "brdf/model_registry.h"

#include "brdf/analytic/lambertian.h"
#include "brdf/util/error.h"

namespace facet {

std::vector<ModelInfo> list_models() {
  return {
      {"lambertian", "ideal diffuse; albedo=0.5 (or albedo=a,b,.. with wavelengths=l1,l2,..), two_sided=0"},
  };
}

BrdfPtr make_model(const std::string& name, const ModelParams& p) {
  BrdfPtr model;
  if (name == "lambertian") {
    auto albedo = p.get_floats("albedo", {0.5f});
    auto lambda = p.get_floats("wavelengths", {});
    SpectrumTable table = albedo.size() == 1 && lambda.empty()
                              ? SpectrumTable::constant(albedo[0])
                              : SpectrumTable(lambda, albedo);
    model = std::make_shared<Lambertian>(table, p.get_int("two_sided", 0) != 0);
  } else {
    std::string names;
    for (const auto& m : list_models()) names += " " + m.name;
    fail("unknown model '", name, "'; known models:", names);
  }
  p.check_unused("model '" + name + "'");
  return model;
}

}  // namespace facet
