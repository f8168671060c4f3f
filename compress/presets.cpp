// The fit presets (see presets.h).
#include "compress/presets.h"

#include "brdf/util/error.h"
#include "brdf/vec.h"
#include "compress/symmetry.h"

namespace facet::compress {

GridSpec make_grid(int nth, int nph, int ntd, int npd, int ng, bool sqrt_th, int ngp, bool f_phi_d) {
  GridSpec g;
  g.theta_h = {nth, 0.f, kPi / 2, sqrt_th ? Spacing::Sqrt : Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_h = {nph, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  g.theta_d = {ntd, 0.f, kPi / 2, Spacing::Uniform, Nodes::CellCentres, false};
  g.phi_d = {npd, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, false};
  g.g = {ng, 0.f, kPi / 2, Spacing::Uniform, Nodes::Endpoints, false};
  g.g_phi = {ngp, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  g.f_phi = {f_phi_d ? npd : 1, 0.f, kPi, Spacing::Uniform, Nodes::CellCentres, true};
  return g;
}

std::string preset_fingerprint(const Preset& p) {
  const FitterOptions& f = p.fitter;
  return str("fitter v", kFitterVersion, "|", p.name, "|", p.grid.describe(), "|prec ", int(p.precision), "|rank ",
             p.max_rank, " ", p.rank_tol, " refit ", p.refit_after_basis, " ", p.refit_sweeps, "|G rank ",
             p.g_max_rank, " ", p.g_rank_tol, "|F rank ", p.f_max_rank, " ", p.f_rank_tol, "|Q rank ", p.q_max_rank, " ",
             p.q_rank_tol, "|band tol ", p.band_tol, "|sweeps ",
             f.max_sweeps, " tol ", f.rel_tol, " ", f.abs_tol, " warm ", f.warm_start, " chains ", f.chains,
             "|wC p ", f.weights.p, " alpha ", f.weights.alpha, " wI^", f.weights.importance_exponent,
             f.weights.log_error ? " log-error" : "", f.weights.log_floor != 1.0 ? str(" floor ", f.weights.log_floor) : std::string(),
             "|further lobes' F floor ", f.further_lobe_f_floor, "|lobes ", f.lobes, " (isotropic ", p.isotropic_lobes,
             p.select_isotropic_lobes ? " or fewer, selected" : "",
             p.isotropic_theta_d ? str(", theta_d ", p.isotropic_theta_d) : std::string(),
             p.isotropic_max_rank ? str(", bases of rank <= ", p.isotropic_max_rank, " for D, G, F, Q") : std::string(),
             p.isotropic_diffuse_shape ? ", diffuse shape" : "", ") rounds ",
             f.lobe_rounds, " x ", f.lobe_round_sweeps, p.narrowing ? "|narrowing" : "", f.diffuse_shape ? "|diffuse shape" : "", "|symmetry tol ", kIsotropyTolerance, " ", kHalfTurnTolerance,
             p.residual.enabled() ? "|" + p.residual.describe() : std::string());
}

std::vector<std::string> preset_names() { return {"paper", "tiny", "default", "fine"}; }

std::vector<std::string> preset_ladder() { return {"tiny", "default", "fine"}; }

namespace {
constexpr double kBasisCost = 0.05;  // the most a D or F basis may raise a band's fit error

// The choices `tiny`, `default` and `fine` share (see `default` below for what each buys):
// half precision, spectral bases for D and G re-fitted after, warm-started neighbouring bands,
// plain alternating least squares with the paper's weights; they differ in grid and ranks.
void frontier_preset(Preset& p, const GridSpec& grid, int rank, double tol, int g_rank, double g_tol, int sweeps,
                     int lobes, int isotropic_lobes, int isotropic_theta_d, int isotropic_rank) {
  p.fitter.lobes = lobes;
  p.isotropic_lobes = isotropic_lobes;
  p.isotropic_theta_d = isotropic_theta_d;
  // Isotropic data: up to isotropic_lobes lobes, as many as lower the error (compress.cpp,
  // choose_lobes). More lobes are not always better off the grid: on a rough copper stand-in
  // (MERL file, `beckmann_conductor metal=copper alpha=0.3`) three lobes read log-RMSE 0.061
  // where one reads 0.0067 (their extra lobes overshoot near grazing, where the grid's
  // weights see little; measured before the further lobes' F floor of fitter.h, which on the
  // analytic copper of test_lobe_selection.cpp took three lobes from 0.063 to 0.0046), while a
  // rough plastic (`plastic alpha=0.3`, analytic) needs three (selection pairs: 0.0078 with
  // one, 0.0034 with two, 0.0026 with three).
  p.select_isotropic_lobes = true;
  // The lobes' narrowing toward grazing, measured from the data (narrowing.h): on the glossy
  // stand-in the default fit's mirror peak at 75/80/85° reads 1.18/1.09/1.37 of the data with it
  // against 0.50/0.27/0.09 without (log-RMSE 0.21 against 0.48; `bench_fit --model glossy
  // --bands 3 --lambda-min 450 --lambda-max 650 [--narrowing 0]`); on data whose peak keeps its
  // width (the Morpho file) no table is kept and the fit is unchanged.
  p.narrowing = true;
  // The diffuse term's shape ρd·Q(θi)·Q(θo) (factored_model.h), for isotropic data: a base seen
  // through a coat dims toward grazing as (1 − F(θi))(1 − F(θo)). On the glossy stand-in (MERL
  // file, `default`) the base at θi = θo = 80° away from the mirror reads 0.081 against the
  // data's 0.083, where a constant ρd gave 0.177; the validation pairs' median relative error
  // falls from 0.135 to 0.018, for 108 bytes. On the anisotropic Morpho file (dark base) it bought
  // nothing measurable (image error 6.4 % against 6.3 %, 128 spp) for 8 % more bytes (a Q per
  // band of 144), so anisotropic data keep a constant ρd.
  p.isotropic_diffuse_shape = true;
  // The log-error weight (weights.h) instead of the paper's wI·wC: on the Morpho file's image
  // the one-lobe default fit reads 6.3 % with it against 7.5 % without (noise removed, same
  // size), and several lobes need it (fitter.h).
  p.fitter.weights.log_error = true;
  // Several lobes: 8 warm-start chains (each chain's first band is fitted greedily, the
  // others warm-started from their neighbour's lobes and back-fitted once).
  if (lobes > 1 || isotropic_lobes > 1) p.fitter.chains = 8;
  p.grid = grid;
  p.precision = Precision::F16;
  p.max_rank = rank;
  // D's and F's ranks: the smallest that raise no band's fit error by more than 5 % (their
  // bases fitted in the fit's own norm, spectral_fit.cpp). Until fitter version 10 the rank
  // was the smallest at which every band's table was within `tol` relative (2e-3 at default):
  // on the Morpho file that took D to rank 16 (the cap), 75.6 kB; by E, rank 9, 53.9 kB, nrmse_cos
  // 0.1185 against 0.1186. On the 195-band isotropic stand-ins the files went from 17.4 / 15.3 /
  // 10.4 / 11.3 / 9.3 kB to 16.9 / 13.3 / 10.9 / 9.9 / 8.4 kB (red plastic, plastic, rough blue,
  // gold, copper) with the log-RMSE within 1 %; 2 % and 10 % chose the same ranks.
  p.rank_tol = kBasisCost;
  p.g_max_rank = g_rank;
  p.g_rank_tol = g_tol;
  p.refit_after_basis = true;
  // Isotropic data: every spectral basis of rank <= isotropic_rank, and F and Q held by bases
  // too (compress.cpp, fit_spectral_bases; a version 8 file). A 195-band RGL file's default
  // fit was 51 kB, three quarters of it F, G, Q per band and D's coefficients; the ranks the
  // tolerances chose (D 16, G 8, F 3-8, Q 2-4) bought nothing over 4 each: log-RMSE on the
  // validation pairs with D/G/F caps 16/8/8 against 4/4/4, both at the tolerances below (`facet
  // measure --isotropic --preset database`, then `facet fit`): red plastic (α 0.08) 0.0357 /
  // 0.0366, rough blue plastic (α 0.3) 0.00501 / 0.00501, gold (GGX α 0.2) 0.00944 / 0.00944,
  // copper (Beckmann α 0.05) 0.0367 / 0.0367, at 18.1 / 13.1 / 20.1 / 17.0 kB against 10.4 /
  // 10.4 / 11.3 / 9.3 kB (a fit of the 195 bands with one basis per table was 50.8 kB, with
  // log-RMSE 0.0344 / - / 0.00944 / -). Tolerances ten times looser chose lower ranks and lost
  // (red plastic 0.051 at 1e-2). Anisotropic data keep F per band: on the Morpho file an F basis
  // of rank 8 took the default fit from 75.6 to 56.0 kB but its nrmse_cos from 0.119 to 0.125
  // (its iridescence moves with θd band by band).
  p.isotropic_max_rank = isotropic_rank;
  p.f_rank_tol = kBasisCost;
  p.band_tol = kBandTolerance;
  p.q_rank_tol = tol;
  p.fitter.warm_start = true;
  p.fitter.max_sweeps = sweeps;
  p.fitter.rel_tol = 1e-5;
  p.summary = str(p.name, ": grid ", grid.theta_h.n, "(sqrt)x", grid.phi_h.n, "x", grid.theta_d.n, "x", grid.phi_d.n,
                  ", G ", grid.g.n, "x", grid.g_phi.n, " (elevation x azimuth), f16, spectral bases for D (rank <= ", rank,
                  ", raising no band's error by more than ", kBasisCost, ") and G (rank <= ", g_rank, "), warm starts, ", lobes,
                  lobes > 1 ? " lobes" : " lobe", " (up to ", isotropic_lobes,
                  " for isotropic data, which need no azimuth, on ", isotropic_theta_d,
                  " theta_d nodes, with spectral bases of rank <= ", isotropic_rank, " for D, G, F and Q), log-error weights");
}
}  // namespace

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
    // 0.019/0.043/0.049 at half the size, 32 x 4 0.023/0.047/0.051. G's tables are as alike
    // from band to band as D's: a basis of rank <= 8 for them too (the G of elevation and
    // azimuth is then a few kB for all bands instead of 256 B per band).
    // Lobes (factored_model.h): one for anisotropic data (the Morpho file's image error: 7.6 %
    // with one, 6.2 % with three at 3x the bytes — fine's place); for isotropic data, where a
    // lobe is a 48th of the size (no azimuth: symmetry.h), up to three, as many as the
    // selection pairs ask for (a rough plastic needs them, a rough conductor is worse with
    // them: see frontier_preset).
    // Isotropic data get 44 θd nodes: their peak grows toward grazing by ~1.6x per degree
    // (the glossy stand-in from 70 to 85°), which F, linear between nodes 2.8° apart (32
    // nodes), overshoots by up to 25 % midway. The MERL stand-ins' log-RMSE at `default`
    // (`facet fit FILE.binary`; before: three lobes on 32 nodes; now the count chosen on 44):
    // glossy 0.083 → 0.043, glossy α0 0.02 0.117 → 0.075, plastic 0.035 → 0.027, rough
    // plastic 0.0069 → 0.0057, dielectric 0.022 → 0.017, gold 0.020 → 0.019, copper 0.0070
    // → 0.0067, silver α 0.02 0.043 → 0.042 (README "Glossy materials" has the table).
    // Not more than 44: with 45 or more cell-centred nodes the last lies beyond 89°, in a MERL
    // file's last θd bin (89–90°), whose values were measured at 89.5°, past the fit's domain
    // (89.43°); fitting that row wrecked the whole fit of the glossy file (log-RMSE 0.16 at 48
    // and 64 nodes against 0.050 and 0.045 without that row).
    frontier_preset(p, make_grid(48, 24, 32, 12, 16, true, 8), 16, 2e-3, 8, 1e-3, 8, 1, 3, 44, 4);
  } else if (name == "tiny") {
    // A small file first: two thirds of the θh and θd nodes, half the φh nodes, G 12 × 4
    // (isotropic: 36 θd nodes, up to two lobes).
    frontier_preset(p, make_grid(32, 12, 24, 8, 12, true, 4), 8, 5e-3, 4, 3e-3, 8, 1, 2, 36, 4);
  } else if (name == "fine") {
    // Fidelity first: default's lobe with a residual table (residual.h) of 24 (θh', square
    // root) × 12 (φh) × 16 (θd) × 6 (φd) nodes at spectral rank 4; for isotropic data up to
    // four lobes on default's 44 θd nodes and the residual (no φh). On the 111 MB Morpho
    // file's image (128 spp against 512, noise removed) it reads 5.5 % [5.1, 5.9] at 290 kB (384x), against default's 6.3 % [5.9, 6.7];
    // measured and not kept: three lobes (the previous fine, 193 kB) 5.8 % (64 spp), three
    // lobes and the residual 5.5 %, rank 8 (524 kB) 5.4 %, 16 × 8 × 12 × 4 (118 kB) 5.8 %, a
    // residual on the whole fit grid (48 × 24 × 32 × 12, rank 16, 14 MB, no smoothing) 5.6 %:
    // that one matches the data on its nodes to 1e-4 of the misfit, yet the validation pairs'
    // median relative error stays 0.11 (0.17 without), as with the fit grid's θh and θd, its φh
    // or its φd doubled — what is left lies between the grid's nodes (the file's own
    // interpolant between its incidences), which no table over (θh, φh, θd, φd) holds. A finer
    // grid alone bought nothing either (θh 64, φh 32, θd 48, φd 16, G 16 × 16: 185 kB, 7.8 %
    // against default's 7.6 % at the time).
    frontier_preset(p, make_grid(48, 24, 32, 12, 16, true, 8), 16, 2e-3, 8, 1e-3, 8, 1, 4, 44, 8);
    p.residual.theta_h = 24;
    p.residual.phi_h = 12;
    p.residual.theta_d = 16;
    p.residual.phi_d = 6;
    p.residual.max_rank = 4;
    p.summary += ", a residual table 24(sqrt)x12x16x6 of spectral rank <= 4";
  } else {
    fail("unknown preset '", name, "' (known: paper, tiny, default, fine)");
  }
  return p;
}

}  // namespace facet::compress
