// The fit presets (see presets.h).
#include "compress/presets.h"

#include "brdf/util/error.h"
#include "brdf/vec.h"

namespace facet::compress {

GridSpec make_grid(int nth, int nph, int ntd, int npd, int ng, bool sqrt_th) {
  GridSpec g;
  g.theta_h = {nth, 0.f, kPi / 2, sqrt_th ? Spacing::Sqrt : Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_h = {nph, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  g.theta_d = {ntd, 0.f, kPi / 2, Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_d = {npd, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, false};
  g.g = {ng, 0.f, kPi / 2, Spacing::Uniform, Nodes::Endpoints, false};
  return g;
}

std::vector<std::string> preset_names() { return {"paper", "default"}; }

Preset make_preset(const std::string& name) {
  Preset p;
  p.name = name;
  if (name == "paper") {
    p.grid = make_grid(45, 10, 45, 90, 45, false);
    p.precision = Precision::F32;
    p.fitter.warm_start = false;
    p.fitter.joint_step = false;  // the paper's plain alternating least squares
    p.fitter.max_sweeps = 50;
    p.fitter.rel_tol = 1e-5;
    p.summary = "paper: grid 45x10x45x90 uniform, every band, f32, independent cold-start fits";
  } else if (name == "default") {
    // Square-root θh spacing resolves narrow peaks (first node at 1.7e-4 rad); 24 φh nodes
    // resolve anisotropy that 10 cannot; φd only moves θi, θo (the G factor), so 12 suffice.
    // Half precision, a rank-limited spectral basis for D, warm-started neighbouring bands.
    // Measured on the analytic Morpho model (49 bands, 360-1000 nm), against `paper`: nrmse
    // 0.2989 vs 0.3071, log-RMSE 0.0385 vs 0.0394, relative error p50 0.063 vs 0.080, and at
    // grazing (> 80°) nrmse 0.9302 vs 0.9313; 64x24x32x16 with 12 sweeps was no better
    // (0.2986, 0.0384, 0.062) at twice the time, 48x24x24x12 slightly worse at grazing.
    p.grid = make_grid(48, 24, 32, 12, 32, true);
    p.precision = Precision::F16;
    p.max_rank = 16;
    p.rank_tol = 2e-3;
    p.refit_after_basis = true;
    // Plain alternating least squares, like the paper: the joint Levenberg-Marquardt step
    // (fitter.h) lowers E on the grid but, measured on the analytic Morpho model (12 bands),
    // raised the off-grid error (nrmse 0.322 vs 0.311, rel p50 0.096 vs 0.060): it follows the
    // F–G trade-off at grazing into tables of extreme dynamic range. Warm-started bands are
    // converged for practical purposes after 8-12 sweeps (12 vs 40: rel p50 0.064 vs 0.060).
    p.fitter.warm_start = true;
    p.fitter.joint_step = false;
    p.fitter.max_sweeps = 8;
    p.fitter.rel_tol = 1e-5;
    // Compressive weight exponent: METHOD.md's p = 1.4 (issue 3: the weights exactly as the
    // paper). Measured alternatives (fitter on the 111 MB
    // `database` Morpho file, 144 bands 360-830 nm; p = 1.4 / 1.2 / 1.0 / 0.7): nrmse_cos
    // 0.298 / 0.289 / 0.281 / 0.268, log-RMSE 0.0481 / 0.0466 / 0.0450 / 0.0424, > 80° nrmse
    // 0.962 / 0.952 / 0.937 / 0.895, relative error p50 0.216 / 0.217 / 0.221 / 0.229,
    // p99 1.24 / 1.33 / 1.45 / 1.76. The file's data are ~11 % (p50) away from the smooth
    // model they were measured from (bench_fit FILE --vs-model morpho), and the factored model
    // cannot follow that part: where it cannot, p = 1.4 lets it sit low on the bright values
    // (the compressed render was darker in the sheen); p = 1.0 gives them more say (rendered
    // object error mean 22.4 % vs 24.2 %) but makes the tails worse (p99 1.45 vs 1.24, and
    // p90/p99 then lose to the paper preset), so it stays an option (FitterOptions::weights.p,
    // bench_fit --wc-p), not the default.
    // Also measured there and not taken: 30 sweeps instead of 8 (rel p50 0.259, nrmse 0.366:
    // lower E on the grid, worse off it), 3-4 sweeps (same as 8), φd 24 or θd 48 (no change),
    // wI exponent 0.5 / 0.7 (no change), rank 0 (0.213, 5x larger file), a non-increasing G
    // (fitter.h monotone_g: no change), the linear rescale of ρd, ρs (fitter.h: nrmse 0.280 but
    // rel p50 0.28-0.30).
    p.summary = "default: grid 48(sqrt)x24x32x12, f16, spectral basis for D (rank <= 16, residual <= 2e-3 per band), warm starts";
  } else {
    fail("unknown preset '", name, "' (known: paper, default)");
  }
  return p;
}

}  // namespace facet::compress
