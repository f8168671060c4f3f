// The fitter on the glossy stand-in (brdf/analytic/glossy.h: a dielectric coat whose peak grows
// ~2·10⁴× and narrows ~4× from normal incidence to 85°, the property of measured paints and
// plastics that one lobe cannot hold), at every preset, near the mirror direction and at
// grazing. What is asserted is what the lobes and their narrowing (narrowing.h) buy over one
// lobe, the factor-2 target at the mirror from normal incidence to 85° (80° at `tiny`,
// which at 85° is held to beating the one-lobe fit), the base seen through the coat toward
// grazing (the diffuse shape), and the bounds.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/merl/merl_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/compress.h"
#include "compress/presets.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;

namespace {
// wi at θi (degrees) in the xz plane, wo its mirror direction.
void mirror_pair(double deg, Vec3& wi, Vec3& wo) {
  const double t = deg * kPiD / 180;
  wi = {float(std::sin(t)), 0.f, float(std::cos(t))};
  wo = {-wi.x, 0.f, wi.z};
}

// fm / fr at the mirror direction of θi (degrees), 550 nm.
double mirror_ratio(const Brdf& model, const Brdf& ref, double deg) {
  Vec3 wi, wo;
  mirror_pair(deg, wi, wo);
  float l[1] = {550.f}, a[1], b[1];
  ref.eval(wi, wo, l, a);
  model.eval(wi, wo, l, b);
  return double(b[0]) / double(a[0]);
}

// The largest |ln(fm / fr)| of the base away from the mirror (wo a quarter turn from wi in
// azimuth), θi and θo over 0..85°, 550 nm: what the coat lets through, (1 − F(θi))(1 − F(θo)).
double worst_base_ratio(const Brdf& model, const Brdf& ref) {
  double worst = 0;
  for (double ti : {0.0, 40.0, 60.0, 70.0, 80.0, 85.0})
    for (double to : {0.0, 40.0, 60.0, 70.0, 80.0, 85.0}) {
      const double a = ti * kPiD / 180, b = to * kPiD / 180;
      Vec3 wi{float(std::sin(a)), 0.f, float(std::cos(a))}, wo{0.f, float(std::sin(b)), float(std::cos(b))};
      float l[1] = {550.f}, x[1], y[1];
      ref.eval(wi, wo, l, x);
      model.eval(wi, wo, l, y);
      worst = std::max(worst, std::abs(std::log(double(y[0]) / double(x[0]))));
    }
  return worst;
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
    // Isotropic: no azimuth, the preset's isotropic θd, and at most its isotropic lobes, the
    // count chosen on the selection pairs (test_lobe_selection.cpp).
    CHECK(r.model.grid.phi_h.n == 1);
    CHECK(r.model.grid.theta_d.n == preset.isotropic_theta_d);
    CHECK(int(r.model.lobes()) <= preset.isotropic_lobes);
    CHECK(r.report.lobe_selection.size() >= r.model.lobes());
    CHECK(r.report.lobe_selection.size() <= size_t(preset.isotropic_lobes));
    CHECK(r.report.bound.ok());
    // Grazing: finite, and the model's largest value within the global bound (checked above)
    // at every grazing pair.
    for (double deg : {80.0, 85.0, 89.0, 89.9}) CHECK(std::isfinite(mirror_ratio(*r.brdf, *glossy, deg)));
    // The narrowing is measured (the peak's half width falls ~3x from 0 to 85°).
    REQUIRE(!r.model.grid.narrowing.empty());
    CHECK(r.model.grid.narrowing.back() < 0.5f);
    // Within a factor 2 of the data at the mirror (measured at tiny / default / fine, 0..85°:
    // 1.06 1.04 1.07 1.19 1.32 1.31 4.61 / 1.02 0.91 1.02 1.12 1.18 1.09 1.37 / 1.02 0.91 1.02
    // 1.12 1.17 1.08 1.37; without the narrowing default read 0.50, 0.27, 0.09 at 75, 80, 85°).
    for (double deg : {0.0, 30.0, 60.0, 70.0, 75.0, 80.0, 85.0}) {
      INFO("mirror at " << deg << " deg: " << mirror_ratio(*r.brdf, *glossy, deg));
      if (deg < 85 || preset.isotropic_lobes >= 3)
        CHECK(std::abs(std::log(mirror_ratio(*r.brdf, *glossy, deg))) < std::log(2.0));
      else
        CHECK(std::abs(std::log(mirror_ratio(*r.brdf, *glossy, deg))) <
              std::abs(std::log(mirror_ratio(*one.brdf, *glossy, deg))));
    }
    // The base away from the mirror, to grazing, within 25 % (the diffuse shape on G's
    // elevation nodes, linear between nodes 6-8° apart, where (1 − F)² falls by up to a third;
    // measured at default: 13 % at θi = 85°, θo = 60°). A constant ρd reads 2.1× the data at
    // θi = θo = 80° (checked below).
    CHECK(r.model.has_diffuse_shape());
    CHECK(worst_base_ratio(*r.brdf, *glossy) < std::log(1.25));
    // The cosine-weighted log error: at most a third of the one-lobe paper fit's (bench_fit's
    // pairs: 0.27 / 0.21 / 0.21 against 0.48 / 0.48 / 0.48 without the narrowing).
    CHECK(r.report.errors.overall.log_rmse < 0.34 * one.report.errors.overall.log_rmse);
  }
  // Without the diffuse shape the base check above fails: a constant ρd cannot dim at grazing.
  o.preset = "default";
  o.diffuse_shape = 0;
  FitResult flat = fit_brdf(*glossy, o);
  CHECK(!flat.model.has_diffuse_shape());
  CHECK(worst_base_ratio(*flat.brdf, *glossy) > std::log(1.5));
}

TEST_CASE("glossy stand-in's MERL file at default: the issue's targets, log-RMSE at most 0.08 and the mirror peak within a factor 2 from normal incidence to 85 deg") {
  // The file `facet measure --model glossy -o glossy.binary` writes (RGB, nearest-bin), fitted
  // as `facet fit glossy.binary` fits it. Measured: log-RMSE 0.043 (one lobe on 44 θd nodes;
  // 0.083 with three on 32), the mirror within 0.56 (85°) to 1.40 (75°) of the file over 0–85°.
  const std::string dir = test::scratch_dir("glossy_merl");
  BrdfPtr glossy = make_model("glossy", ModelParams::parse({}, "test"));
  write_merl_from_model(*glossy, dir + "/glossy.binary");
  BrdfPtr file = load_material_file(dir + "/glossy.binary");
  FitOptions o;
  o.progress = false;
  o.input_file = dir + "/glossy.binary";
  FitResult r = fit_brdf(*file, o);
  INFO(r.model.lobes() << " lobes, " << r.report.output_bytes << " B, log-rmse " << r.report.errors.overall.log_rmse);
  CHECK(r.model.grid.theta_d.n == make_preset("default").isotropic_theta_d);
  CHECK(r.report.errors.overall.log_rmse <= 0.08);
  CHECK(r.report.bound.ok());
  CHECK(r.report.local_bound.ok());
  std::vector<float> a(3), b(3);
  for (double deg = 0; deg <= 85; deg += 1) {
    Vec3 wi, wo;
    mirror_pair(deg, wi, wo);
    file->eval_bands(wi, wo, a);
    r.brdf->eval_bands(wi, wo, b);
    INFO("mirror at " << deg << " deg: " << b[1] / a[1] << " of the file (green)");
    CHECK(std::abs(std::log(double(b[1]) / double(a[1]))) < std::log(2.0));
  }
}
