// The fitter on the glossy stand-in (brdf/analytic/glossy.h: a dielectric coat whose peak grows
// ~2·10⁴× and narrows ~4× from normal incidence to 85°, the property of measured paints and
// plastics that one lobe cannot hold), at every preset, near the mirror direction and at
// grazing. What is asserted is what the lobes buy over one lobe, the factor-2 target at
// the mirror where it is reached (θi up to 70°), and the bounds; beyond 75° the fit is still
// short of it (README, issue 20's note), and the test holds it to at least the one-lobe fit there.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/compress.h"
#include "compress/presets.h"

using namespace facet;
using namespace facet::compress;

namespace {
// fm / fr at the mirror direction of θi (degrees), 550 nm.
double mirror_ratio(const Brdf& model, const Brdf& ref, double deg) {
  const double t = deg * kPiD / 180;
  Vec3 wi{float(std::sin(t)), 0.f, float(std::cos(t))}, wo{-wi.x, 0.f, wi.z};
  float l[1] = {550.f}, a[1], b[1];
  ref.eval(wi, wo, l, a);
  model.eval(wi, wo, l, b);
  return double(b[0]) / double(a[0]);
}
}  // namespace

TEST_CASE("glossy stand-in: lobes follow the peak that grows and narrows toward grazing, at each preset") {
  BrdfPtr glossy = make_model("glossy", ModelParams::parse({}, "test"));
  FitOptions o;
  o.progress = false;
  o.wavelengths = {450.f, 550.f, 650.f};
  o.validation_pairs = 8192;
  // One lobe with the paper's weights (the model and fit before lobes), on default's grid: the
  // reference point.
  o.preset = "default";
  FitterOptions paper_fit = make_preset("default").fitter;
  paper_fit.lobes = 1;
  paper_fit.weights.log_error = false;
  paper_fit.progress = false;
  o.fitter = &paper_fit;
  FitResult one = fit_brdf(*glossy, o);
  o.fitter = nullptr;
  // It misses the mirror peak already at 60° (measured 0.13 of the data): the factor-2 check
  // below can fail.
  CHECK(std::abs(std::log(mirror_ratio(*one.brdf, *glossy, 60))) > std::log(2.0));
  for (const std::string& p : preset_ladder()) {
    o.preset = p;
    FitResult r = fit_brdf(*glossy, o);
    const Preset preset = make_preset(p);
    INFO(p << ": " << r.model.lobes() << " lobes, " << r.report.output_bytes << " B, log-rmse "
           << r.report.errors.overall.log_rmse << " (one lobe, paper weights " << one.report.errors.overall.log_rmse << ")");
    // Isotropic: no azimuth, the preset's isotropic lobes.
    CHECK(r.model.grid.phi_h.n == 1);
    CHECK(int(r.model.lobes()) == preset.isotropic_lobes);
    CHECK(r.report.bound.ok());
    // Grazing: finite, and the model's largest value within the global bound (checked above)
    // at every grazing pair.
    for (double deg : {80.0, 85.0, 89.0, 89.9}) CHECK(std::isfinite(mirror_ratio(*r.brdf, *glossy, deg)));
    if (preset.isotropic_lobes < 3) continue;
    // Three lobes or more: within a factor 2 of the data at the mirror up to 70° (measured:
    // 1.11, 1.11, 0.93, 0.70 at 0, 30, 60, 70°), and from 75° to 85°, where they are not yet
    // (0.50, 0.27, 0.09), closer than the one-lobe paper fit (0.004, 0.001, 0.002).
    for (double deg : {0.0, 30.0, 60.0, 70.0}) {
      INFO("mirror at " << deg << " deg: " << mirror_ratio(*r.brdf, *glossy, deg));
      CHECK(std::abs(std::log(mirror_ratio(*r.brdf, *glossy, deg))) < std::log(2.0));
    }
    for (double deg : {75.0, 80.0, 85.0})
      CHECK(std::abs(std::log(mirror_ratio(*r.brdf, *glossy, deg))) <
            std::abs(std::log(mirror_ratio(*one.brdf, *glossy, deg))));
    // The cosine-weighted log error: at most half the one-lobe paper fit's (measured 0.46 vs 1.26).
    CHECK(r.report.errors.overall.log_rmse < 0.5 * one.report.errors.overall.log_rmse);
  }
}
