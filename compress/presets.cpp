// The fit presets (see presets.h).
#include "compress/presets.h"

#include "brdf/util/error.h"
#include "brdf/vec.h"

namespace facet::compress {

GridSpec make_grid(int nth, int nph, int ntd, int npd, int ng, bool sqrt_th, int ngp) {
  GridSpec g;
  g.theta_h = {nth, 0.f, kPi / 2, sqrt_th ? Spacing::Sqrt : Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_h = {nph, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  g.theta_d = {ntd, 0.f, kPi / 2, Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_d = {npd, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, false};
  g.g = {ng, 0.f, kPi / 2, Spacing::Uniform, Nodes::Endpoints, false};
  g.g_phi = {ngp, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  return g;
}

std::string preset_fingerprint(const Preset& p) {
  const FitterOptions& f = p.fitter;
  return str("fitter v", kFitterVersion, "|", p.name, "|", p.grid.describe(), "|prec ", int(p.precision), "|rank ",
             p.max_rank, " ", p.rank_tol, " refit ", p.refit_after_basis, " ", p.refit_sweeps, "|G rank ",
             p.g_max_rank, " ", p.g_rank_tol, "|sweeps ",
             f.max_sweeps, " tol ", f.rel_tol, " ", f.abs_tol, " warm ", f.warm_start, " chains ", f.chains,
             "|wC p ", f.weights.p, " alpha ", f.weights.alpha, " wI^", f.weights.importance_exponent);
}

std::vector<std::string> preset_names() { return {"paper", "tiny", "default", "fine"}; }

std::vector<std::string> preset_ladder() { return {"tiny", "default", "fine"}; }

Preset make_preset(const std::string& name) {
  Preset p;
  p.name = name;
  if (name == "paper") {
    p.grid = make_grid(45, 10, 45, 90, 45, false);
    p.precision = Precision::F32;
    p.fitter.warm_start = false;
    p.fitter.max_sweeps = 50;
    p.fitter.rel_tol = 1e-5;
    p.summary = "paper: grid 45x10x45x90 uniform, f32, independent cold-start fits of every band given";
  } else if (name == "default") {
    // Square-root θh spacing resolves narrow peaks (first node at 1.7e-4 rad); 24 φh nodes
    // resolve anisotropy that 10 cannot; φd only moves θi, θo (the G factor), so 12 suffice.
    // Half precision, a rank-limited spectral basis for D, warm-started neighbouring bands,
    // which are converged for practical purposes after 8 sweeps (more sweeps lower E on the
    // grid, not the error off it). Plain alternating least squares with the paper's weights
    // (p = 1.4). What each choice buys is measured by `bench_fit FILE` and `bench_fit --cases`
    // (README "Compression presets" quotes it).
    // G depends on the azimuth too (8 nodes over the period π): anisotropic shadowing — ridges
    // that hide a surface from across them but not along — is a product of one factor per
    // direction, which a G of elevation alone cannot hold. On the Morpho file it is most of
    // the one-lobe model's error: the weighted misfit E/E_data at 480/550/620 nm falls from
    // 0.051/0.068/0.065 (G of elevation, 32 nodes) to 0.018/0.043/0.049 (32 x 8); 16 x 8 gives
    // 0.019/0.043/0.049 at half the size, 32 x 4 0.023/0.047/0.051.
    p.grid = make_grid(48, 24, 32, 12, 16, true, 8);
    p.precision = Precision::F16;
    p.max_rank = 16;
    p.rank_tol = 2e-3;
    // G's tables are as alike from band to band as D's: a basis of rank <= 8 for them too (the
    // G of elevation and azimuth is then a few kB for all bands instead of 256 B per band).
    p.g_max_rank = 8;
    p.g_rank_tol = 1e-3;
    p.refit_after_basis = true;
    p.fitter.warm_start = true;
    p.fitter.max_sweeps = 8;
    p.fitter.rel_tol = 1e-5;
    p.summary = "default: grid 48(sqrt)x24x32x12, G 16x8 (elevation x azimuth), f16, spectral basis for D (rank <= 16, residual <= 2e-3 per band), warm starts";
  } else if (name == "tiny") {
    // The default's choices on a coarser grid, for a small file first: half the θh and φh
    // nodes, G 12 × 4, a D basis of rank ≤ 8.
    p.grid = make_grid(32, 12, 24, 8, 12, true, 4);
    p.precision = Precision::F16;
    p.max_rank = 8;
    p.rank_tol = 5e-3;
    p.g_max_rank = 4;
    p.g_rank_tol = 3e-3;
    p.refit_after_basis = true;
    p.fitter.warm_start = true;
    p.fitter.max_sweeps = 8;
    p.fitter.rel_tol = 1e-5;
    p.summary = "tiny: grid 32(sqrt)x12x24x8, G 12x4, f16, spectral basis for D (rank <= 8), warm starts";
  } else if (name == "fine") {
    // The default's choices on a finer grid, for fidelity first: θh 64, φh 32, θd 48, φd 16,
    // G 16 × 16, a D basis of rank ≤ 32 held to a 5e-4 residual, more sweeps.
    p.grid = make_grid(64, 32, 48, 16, 16, true, 16);
    p.precision = Precision::F16;
    p.max_rank = 32;
    p.rank_tol = 5e-4;
    p.g_max_rank = 16;
    p.g_rank_tol = 3e-4;
    p.refit_after_basis = true;
    p.fitter.warm_start = true;
    p.fitter.max_sweeps = 12;
    p.fitter.rel_tol = 1e-5;
    p.summary = "fine: grid 64(sqrt)x32x48x16, G 16x16, f16, spectral basis for D (rank <= 32), warm starts";
  } else {
    fail("unknown preset '", name, "' (known: paper, tiny, default, fine)");
  }
  return p;
}

}  // namespace facet::compress
