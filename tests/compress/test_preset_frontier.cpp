// Regression test of the shipped presets on a small Morpho file (issue 10 §3): the bundled
// scene's material — the anisotropic multilayer thin film with ridge shadowing
// (brdf/analytic/morpho.h) — measured at the `small` acquisition preset (8 bands over
// 400–700 nm, 8 φi × 6 θi) and fitted with tiny, default and fine as shipped. Each preset's
// BRDF-space error must stay under a threshold set from its measured value, and the
// thresholds must be able to fail: a default fit whose G has lost its azimuth (the change
// that took the bundled scene's image error from 25 % to 7.5 %) lies above default's.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_tables.h"
#include "compress/compress.h"
#include "compress/presets.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;

TEST_CASE("every preset on a small Morpho file: BRDF-space errors within the measured frontier") {
  std::string dir = test::scratch_dir("preset_frontier");
  BrdfPtr model = make_model("morpho", ModelParams::parse({}, "test"));
  AcquisitionSettings s = acquisition_preset("small", false, false);
  s.progress = false;
  const std::string file = dir + "/morpho_small.bsdf";
  write_rgl_file(file, acquire_rgl(*model, s));
  BrdfPtr measured = load_measured(file, {});

  FitOptions o;
  o.progress = false;
  o.validation_pairs = 8000;
  o.input_file = file;
  // Thresholds: the measured nrmse_cos (tiny 0.148, default 0.144, fine 0.132 on this file,
  // with the log-error weights and fine's residual table; 0.129 with three lobes instead, 0.160
  // with the residual unsmoothed; 0.190, 0.180, 0.180 with the paper's
  // weights and one lobe) plus 10 %. The fit is deterministic (fixed warm-start chains,
  // whatever the thread count), so on one build the figures repeat exactly; the margin is for
  // other compilers and libm, whose rounding differences move these figures by far less than
  // 1 %. The regression it guards against — G without its azimuth — costs +25 % (0.180,
  // checked below).
  const std::vector<double> threshold{0.163, 0.158, 0.145};
  std::vector<double> err, bytes;
  for (const std::string& p : preset_ladder()) {
    o.preset = p;
    FitResult r = fit_brdf(*measured, o);
    err.push_back(r.report.errors.overall.nrmse);
    bytes.push_back(double(r.report.output_bytes));
    INFO(p << ": " << bytes.back() << " B, " << r.report.ratio << "x, nrmse_cos " << err.back() << ", >80deg "
           << r.report.errors.grazing.nrmse << ", bound " << r.report.bound.max_ratio << " at theta_i "
           << std::acos(r.report.bound.wi.z) * 180 / kPi << ", theta_o " << std::acos(r.report.bound.wo.z) * 180 / kPi
           << ", local bound " << r.report.local_bound.max_ratio);
    // The bound, as fitted (before the file's clamp): one lobe within it (fine's residual too:
    // 0.18); three lobes read 5.1 at θ ≈ 89.1° / 89.7° on this coarse file (beyond the fit's
    // domain, raised to its edge; the file clamps at 2): an open overshoot of the further lobes
    // at extreme grazing (issue 20's note), held here to at most 10 so that it cannot grow unseen.
    if (make_preset(p).fitter.lobes == 1) CHECK(r.report.bound.ok());
    else CHECK(r.report.bound.max_ratio < 10);
    CHECK(err.back() <= threshold[err.size() - 1]);
    // The Morpho's lobe keeps its width toward grazing (its lamellae's roughness does not
    // depend on the angle): the narrowing estimate (narrowing.h) keeps no table, and every
    // preset fits this anisotropic file with the plain D(θh, φh).
    CHECK(r.model.grid.narrowing.empty());
  }
  REQUIRE(err.size() == 3);
  CHECK(bytes[0] < bytes[1]);
  CHECK(bytes[1] < bytes[2]);
  CHECK(err[1] < err[0]);
  CHECK(err[2] < err[1]);
  // The default preset with G of elevation only (one azimuth node, as the paper's).
  Preset d = make_preset("default");
  GridSpec g1 = d.grid;
  g1.g_phi = GridSpec{}.g_phi;  // one node
  o.preset = "default";
  o.grid = &g1;
  FitResult flat = fit_brdf(*measured, o);
  INFO("default with G of elevation only: nrmse_cos " << flat.report.errors.overall.nrmse);
  CHECK(flat.report.errors.overall.nrmse > threshold[1]);
}
