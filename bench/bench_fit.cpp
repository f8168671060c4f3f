// Benchmark of the compression fit (issues 3 and 10): fit time, resampling time, peak memory,
// size, ratio and BRDF-space error per preset (tiny, default, fine and paper unless --presets
// says otherwise) on the same input, each run in its own child process (so each peak-memory
// figure is its own), and each preset's ratios to the paper's measured in one run. With
// --scene, the image's compression error per preset too (facet run --frontier on the scene,
// with the fits of those child processes in its cache). Targets: default preset under 60 s
// wall on this 2-core machine, resampling included, under 4 GB peak, ratio >= 1000x on the
// `database` Morpho file, with an error no worse than the paper preset's.
//
// Usage: bench_fit FILE [options]         a measured file (.bsdf / .binary)
//        bench_fit --scene scenes/morpho.json [--out DIR] [--presets ...]  every measured file
//                  of the scene per preset, then the image error per preset (the frontier)
//        bench_fit --synthetic [options]  a synthetic Morpho-like stand-in (see below)
//        bench_fit --cases     the stiff and extreme cases of issue 3 as a table (small grid)
//        bench_fit --model NAME [--param k=v ...] [options]  an analytic model, fitted at
//                  --bands N wavelengths over 360-1000 nm (195 by default; --lambda-min/max narrow it)
// Options: --presets tiny,default,fine,paper  --threads N  --lambda-min X --lambda-max Y  --bands N
//          (synthetic: N bands instead of 195)
//          --grid TH,PH,TD,PD,G[,GPHI] --sqrt 0|1 --sweeps N --tol X --rank K --warm 0|1 --chains N
//          --wi-exp Q (wI^Q) --wc-p P
//          --lobes K --rounds R --round-sweeps S (every preset: K lobes, R back-fitting rounds of S sweeps)
//          --f-phi 0|1 (every preset: F of θd, or of θd and φd)
//          --narrowing 0|1 (every preset: D without or with the narrowing toward grazing, narrowing.h)
//          --diffuse-shape 0|1 (every preset: a constant ρd or ρd·Q(θi)·Q(θo), factored_model.h)
//          --log-floor E (default preset: ε of the log-error weight, weights.h; 1 is the shipped)
//          --save FILE (the fit written as an .fbrdf)  --diag (where the residuals are), FILE --vs-model NAME (the file against a model)
//          (the last group overrides the default preset, for experiments)
// The synthetic input is the tests' anisotropic GGX (tests/compress/test_models.h): αx = 0.06,
// αy = 0.3, lobe width ∝ (λ/550)^-0.5, a blue Schlick F0 peak at 470 nm over a dark diffuse
// base, 195 bands over 360-1000 nm like the RGL database's spectral files. For synthetic and
// analytic input the "input size" is the size an RGL `database` anisotropic file has for that
// many bands (111 MB at 195), labelled as such.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>
#include <thread>
#include <string>
#include <vector>

#include "brdf/measured_file.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/util/progress.h"
#include "brdf/angles.h"
#include "analysis/run/scene_run.h"
#include "compress/compress.h"
#include "compress/fit_cache.h"
#include "renderer/scene/scene_loader.h"
#include "compress/metrics.h"
#include "compress/resample.h"
#include "tests/compress/test_models.h"

using namespace facet;

namespace {

struct Args {
  std::string file, model;
  std::vector<std::string> params;
  bool synthetic = false;
  std::vector<std::string> presets{"tiny", "default", "fine", "paper"};
  std::string scene, out = "out/bench_fit_frontier";
  int threads = 0;
  float lmin = 0, lmax = 1e30f;
  std::vector<int> grid;
  int bands = 195;
  int sqrt_th = -1, sweeps = -1, rank = -1, warm = -1, chains = -1;
  int lobes = 0, rounds = -1, round_sweeps = -1;  // every preset: its lobes and back-fitting
  int f_phi = -1;                                  // every preset: F of (θd, φd) (1) or θd (0)
  double tol = -1, wi_exp = -1, wc_p = -1;
  bool diag = false;
  std::string save;  ///< --save FILE: the last preset's fit written as an .fbrdf (for inspection)
  int narrowing = -1;   ///< --narrowing 0|1: every preset without or with the lobes' narrowing
  int diffuse_shape = -1;  ///< --diffuse-shape 0|1: every preset with a constant ρd or ρd·Q(θi)·Q(θo)
  double log_floor = -1;  ///< --log-floor E: ε of the log-error weight (weights.h)
  std::string vs_model;  ///< --vs-model NAME: error of the file itself against an analytic model
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) out.push_back(x);
  return out;
}

std::shared_ptr<test::TestGgx> synthetic(int nb) {
  auto g = std::make_shared<test::TestGgx>();
  g->ax = 0.06f;
  g->ay = 0.3f;
  g->alpha_exponent = -0.5f;
  std::vector<float> l, f0, rd;
  for (int i = 0; i < nb; ++i) {
    float lam = 360.f + 640.f * i / float(std::max(1, nb - 1));
    l.push_back(lam);
    f0.push_back(0.04f + 0.8f * std::exp(-0.5f * std::pow((lam - 470.f) / 35.f, 2.f)));
    rd.push_back(0.02f + 0.01f * (lam > 600.f));
  }
  g->f0 = SpectrumTable(l, f0);
  g->rho_d = SpectrumTable(l, rd);
  g->native = l;
  g->prepare_bands();
  return g;
}


// --diag: where the residuals of a fit are. Relative error |fm − fr|/(fr + eps) of fr over the
// validation pairs, its median binned by max(θi, θo), θh and θd, for a few bands; and the same
// at the fit-grid nodes themselves (on-grid) against off-grid pairs, which separates what the
// model cannot represent from what the interpolation between nodes loses.
void print_diag(const Brdf& ref, const compress::FitResult& r) {
  const auto& lam = r.model.wavelengths;
  std::vector<size_t> picks;
  for (float want : {400.f, 450.f, 500.f, 600.f, 750.f}) {
    size_t best = 0;
    for (size_t b = 0; b < lam.size(); ++b)
      if (std::abs(lam[b] - want) < std::abs(lam[best] - want)) best = b;
    if (std::find(picks.begin(), picks.end(), best) == picks.end()) picks.push_back(best);  // each band once
  }
  auto rnb = ref.bands();
  auto errs = [&](const std::vector<Vec3>& wi, const std::vector<Vec3>& wo, size_t b, std::vector<float>& rel,
                  std::vector<float>& frv) {
    std::vector<float> a(std::max<size_t>(1, rnb.size())), m(lam.size());
    rel.clear();
    frv.clear();
    double mean = 0;
    std::vector<float> fr(wi.size()), fm(wi.size());
    size_t rb = 0;
    for (size_t k = 0; k < rnb.size(); ++k) if (rnb[k] == lam[b]) rb = k;
    for (size_t p = 0; p < wi.size(); ++p) {
      if (rnb.empty()) ref.eval(wi[p], wo[p], std::span<const float>(&lam[b], 1), std::span<float>(a.data(), 1));
      else ref.eval_bands(wi[p], wo[p], a);
      r.brdf->eval_bands(wi[p], wo[p], m);
      fr[p] = rnb.empty() ? a[0] : a[rb];
      fm[p] = m[b];
      mean += fr[p];
    }
    mean /= double(std::max<size_t>(1, wi.size()));
    double eps = std::max(1e-3 * mean, 1e-12);
    for (size_t p = 0; p < wi.size(); ++p) {
      rel.push_back(float(std::abs(fm[p] - fr[p]) / (std::abs(fr[p]) + eps)));
      frv.push_back(fm[p] - fr[p]);
    }
  };
  auto median = [](std::vector<float> v) {
    if (v.empty()) return 0.f;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  compress::ValidationSet vs = compress::make_validation_set(ref, 16384, compress::validation_seed(ref));
  compress::SampleSet ss = compress::make_sample_set(r.model.grid);
  // A subsample of the grid nodes (every 7th) for the on-grid error.
  std::vector<Vec3> gwi, gwo;
  for (size_t j = 0; j < ss.size(); j += 7) {
    gwi.push_back(ss.wi[j]);
    gwo.push_back(ss.wo[j]);
  }
  for (size_t b : picks) {
    std::vector<float> rel, d, grel, gd;
    errs(vs.wi, vs.wo, b, rel, d);
    errs(gwi, gwo, b, grel, gd);
    std::printf("diag band %.0f nm: rel p50 off-grid (validation) %.3f, on-grid nodes %.3f\n", lam[b], median(rel),
                median(grel));
    auto binned = [&](const char* name, auto key, int nbins, double lo, double hi, const std::vector<Vec3>& wi,
                      const std::vector<Vec3>& wo, const std::vector<float>& e, const std::vector<float>& sd) {
      std::vector<std::vector<float>> bins(nbins);
      std::vector<double> bias(nbins, 0.0);
      for (size_t p = 0; p < wi.size(); ++p) {
        double x = key(wi[p], wo[p]);
        int k = std::clamp(int((x - lo) / (hi - lo) * nbins), 0, nbins - 1);
        bins[k].push_back(e[p]);
        bias[k] += sd[p] > 0 ? 1 : -1;
      }
      std::printf("  %-10s", name);
      for (int k = 0; k < nbins; ++k)
        std::printf(" %5.0f:%5.3f(%+.2f,n%zu)", lo + (hi - lo) * (k + 0.5) / nbins, median(bins[k]),
                    bins[k].empty() ? 0.0 : bias[k] / bins[k].size(), bins[k].size());
      std::printf("\n");
    };
    const double deg = 180.0 / kPiD;
    auto th_max = [&](const Vec3& i, const Vec3& o) { return std::max(theta_of(i), theta_of(o)) * deg; };
    auto th_h = [&](const Vec3& i, const Vec3& o) { return dirs_to_half_diff(i, o).theta_h * deg; };
    auto th_d = [&](const Vec3& i, const Vec3& o) { return dirs_to_half_diff(i, o).theta_d * deg; };
    auto ph_d = [&](const Vec3& i, const Vec3& o) { return dirs_to_half_diff(i, o).phi_d * deg; };
    binned("max th_io", th_max, 9, 0, 90, vs.wi, vs.wo, rel, d);
    binned("  on-grid", th_max, 9, 0, 90, gwi, gwo, grel, gd);
    binned("theta_h", th_h, 9, 0, 90, vs.wi, vs.wo, rel, d);
    binned("  on-grid", th_h, 9, 0, 90, gwi, gwo, grel, gd);
    binned("theta_d", th_d, 9, 0, 90, vs.wi, vs.wo, rel, d);
    binned("  on-grid", th_d, 9, 0, 90, gwi, gwo, grel, gd);
    binned("phi_d", ph_d, 6, 0, 180, vs.wi, vs.wo, rel, d);
  }
}

// An analytic model's fit at the mirror direction (issue 20's glossy target: within a factor 2
// of the data for θi from 60° to 85°): fit / data at 550 nm in the plane φ = 0.
void print_mirror_ratios(const Brdf& ref, const Brdf& fit, const std::string& preset) {
  std::printf("%-8s fit/data at the mirror, 550 nm, theta_i:", preset.c_str());
  for (double deg : {0.0, 30.0, 60.0, 70.0, 75.0, 80.0, 85.0}) {
    const double t = deg * kPiD / 180;
    Vec3 wi{float(std::sin(t)), 0.f, float(std::cos(t))}, wo{-wi.x, 0.f, wi.z};
    float l[1] = {550.f}, a[1], b[1];
    ref.eval(wi, wo, l, a);
    fit.eval(wi, wo, l, b);
    std::printf("  %g: %.3g", deg, double(b[0]) / double(a[0]));
  }
  std::printf("\n");
}

// Run one preset; returns the report as JSON text (in the child).
std::string run_one(const Args& a, const std::string& preset) {
  BrdfPtr brdf;
  compress::FitOptions o;
  o.preset = preset;
  o.threads = a.threads;
  o.lambda_min = a.lmin;
  o.lambda_max = a.lmax;
  o.progress = false;
  if (!a.model.empty()) {
    brdf = make_model(a.model, ModelParams::parse(a.params, "--param"));
    o.input_name = "model " + a.model;
    const float lo = a.lmin > 0 ? a.lmin : 360.f, hi = a.lmax < 1e29f ? a.lmax : 1000.f;
    for (int i = 0; i < a.bands; ++i) o.wavelengths.push_back(lo + (hi - lo) * i / float(std::max(1, a.bands - 1)));
    o.input_bytes = uint64_t(111e6 * a.bands / 195.0);
  } else if (a.synthetic) {
    brdf = synthetic(a.bands);
    o.input_name = "synthetic Morpho-like GGX (" + std::to_string(a.bands) + " bands)";
    // The size a `database` anisotropic RGL file would have for these bands (111 MB at 195).
    o.input_bytes = uint64_t(111e6 * a.bands / 195.0);
  } else {
    LoadOptions lo;
    lo.lambda_min = a.lmin;
    lo.lambda_max = a.lmax;
    brdf = load_measured(a.file, lo);
    o.input_name = a.file;
    o.input_file = a.file;
  }
  compress::Preset p = compress::make_preset(preset);
  compress::GridSpec grid = p.grid;
  compress::FitterOptions fo = p.fitter;
  if (preset == "default") {
    // Only what is overridden is passed: a grid or fitter options given are fitted as given
    // (compress.h: no azimuth axes from the data's symmetry, the fitter's lobe count).
    if (a.grid.size() == 5 || a.grid.size() == 6) {
      grid = compress::make_grid(a.grid[0], a.grid[1], a.grid[2], a.grid[3], a.grid[4],
                                 a.sqrt_th < 0 ? true : a.sqrt_th == 1, a.grid.size() == 6 ? a.grid[5] : 1);
      o.grid = &grid;
    }
    const bool fitter_override = a.sweeps > 0 || a.tol >= 0 || a.warm >= 0 || a.chains > 0 || a.wi_exp >= 0 || a.wc_p >= 0 ||
                                 a.log_floor > 0;
    if (a.sweeps > 0) fo.max_sweeps = a.sweeps;
    if (a.tol >= 0) fo.rel_tol = a.tol;
    if (a.warm >= 0) fo.warm_start = a.warm == 1;
    if (a.chains > 0) fo.chains = a.chains;
    if (a.wi_exp >= 0) fo.weights.importance_exponent = a.wi_exp;
    if (a.wc_p >= 0) fo.weights.p = a.wc_p;
    if (a.log_floor > 0) fo.weights.log_floor = a.log_floor;
    if (a.rank >= 0) o.max_rank = a.rank;
    if (fitter_override) o.fitter = &fo;
  }
  if (a.f_phi >= 0) {
    if (!o.grid) grid = p.grid;
    grid.f_phi.n = a.f_phi == 1 ? grid.phi_d.n : 1;
    o.grid = &grid;
  }
  o.narrowing = a.narrowing;
  o.diffuse_shape = a.diffuse_shape;
  if (a.lobes > 0 || a.rounds >= 0 || a.round_sweeps > 0 || a.chains > 0) {
    if (a.chains > 0) fo.chains = a.chains;
    if (a.lobes > 0) fo.lobes = a.lobes;
    if (a.rounds >= 0) fo.lobe_rounds = a.rounds;
    if (a.round_sweeps > 0) fo.lobe_round_sweeps = a.round_sweeps;
    o.fitter = &fo;
  }
  compress::FitResult r = compress::fit_brdf(*brdf, o);
  if (a.diag) print_diag(*brdf, r);
  if (!a.save.empty()) compress::save_fit(r, a.save);
  if (!a.model.empty()) print_mirror_ratios(*brdf, *r.brdf, preset);
  std::fflush(stdout);
  auto j = r.report.to_json(false);
  return j.dump();
}

// The stiff/extreme-case table: each case fitted on a 32x16x32x16 grid (default-preset
// fitter run to convergence: up to 200 sweeps; f32, no basis) at 450/550/650 nm, with each
// shipped preset's fitter options.
int run_cases() {
  using test::TestGgx;
  using test::EditedBrdf;
  auto ggx = [](float ax, float ay) {
    auto g = std::make_shared<TestGgx>();
    g->ax = ax;
    g->ay = ay;
    return g;
  };
  auto base = ggx(0.2f, 0.3f);
  const float c80 = std::cos(80.f * kPi / 180.f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    std::string name;
    std::shared_ptr<Brdf> brdf;
  };
  auto diffuse = ggx(0.2f, 0.2f);
  diffuse->f0 = SpectrumTable::constant(0.f);
  std::vector<Case> cases = {
      {"near-mirror a=0.002", ggx(0.002f, 0.002f)},
      {"very rough a=1", ggx(1.f, 1.f)},
      {"pure diffuse", std::make_shared<EditedBrdf>(*diffuse, [](const Vec3& wi, const Vec3& wo, float, float) {
         return wi.z > 0 && wo.z > 0 ? 0.3f * kInvPi : 0.f; })},
      {"anisotropy ax/ay=50", ggx(0.5f, 0.01f)},
      {"band 550 all zero", std::make_shared<EditedBrdf>(*base, [](const Vec3&, const Vec3&, float l, float v) {
         return l == 550.f ? 0.f : v; })},
      {"NaN/neg/huge at 450", std::make_shared<EditedBrdf>(*base, [=](const Vec3& wi, const Vec3& wo, float l, float v) {
         if (l != 450.f) return v;
         uint32_t h = uint32_t(std::abs(wi.x * 7919.f + wo.y * 104729.f + wi.z * 1299709.f));
         return h % 7 == 0 ? nan : h % 11 == 0 ? -1.f : h % 13 == 0 ? 1e30f : v; })},
      {"data only >80 deg", std::make_shared<EditedBrdf>(*base, [=](const Vec3& wi, const Vec3& wo, float, float v) {
         return (wi.z < c80 || wo.z < c80) ? v : nan; })},
      {"data only <80 deg", std::make_shared<EditedBrdf>(*base, [=](const Vec3& wi, const Vec3& wo, float, float v) {
         return (wi.z < c80 || wo.z < c80) ? nan : v; })},
  };
  std::printf("%-22s %7s %6s %10s %9s %9s %9s %8s %8s %8s %8s %s\n", "case", "sweeps", "conv", "E/E_data",
              "nrmse", "log-rmse", "rel p50", "NaN", "neg", "huge", "finite", "tables>=0");
  compress::GridSpec grid = compress::make_grid(32, 16, 32, 16, 16, true);
  for (const std::string& preset : compress::preset_names()) {
  compress::FitterOptions fo = compress::make_preset(preset).fitter;
  fo.max_sweeps = 200;
  fo.progress = false;
  std::printf("-- the %s preset's fitter options\n", preset.c_str());
  for (const auto& c : cases) {
    compress::FitOptions o;
    o.grid = &grid;
    o.fitter = &fo;
    o.precision = 0;
    o.max_rank = 0;
    o.progress = false;
    o.validation_pairs = 4000;
    o.wavelengths = {450.f, 550.f, 650.f};
    compress::FitResult r = compress::fit_brdf(*c.brdf, o);
    int sweeps = 0, conv = 0;
    double erel = 0;
    bool finite = true, nonneg = true;
    for (const auto& b : r.report.bands) {
      sweeps = std::max(sweeps, b.sweeps);
      conv += b.converged;
      erel = std::max(erel, b.E_rel);
      finite &= std::isfinite(b.E);
    }
    for (const auto& t : r.model.bands) {
      for (const auto* v : {&t.D, &t.F, &t.G})
        for (float x : *v) {
          finite &= std::isfinite(x);
          nonneg &= x >= 0;
        }
      nonneg &= t.rho_d >= 0 && t.rho_s >= 0;
    }
    const auto& e = r.report.errors.overall;
    const auto& m = r.report.values;
    std::printf("%-22s %7d %4d/3 %10.3g %9.4g %9.4g %9.4g %8llu %8llu %8llu %8s %s\n", c.name.c_str(), sweeps, conv,
                erel, e.nrmse, e.log_rmse, e.rel_p50, (unsigned long long)m.nan, (unsigned long long)m.negative,
                (unsigned long long)m.huge, finite ? "yes" : "NO", nonneg ? "yes" : "NO");
  }
  }
  std::printf("(masked nodes per case: below horizon and grazing as in the report; NaN counts include\n"
              " the values outside the kept domain for the partial-domain cases)\n");
  return 0;
}


// --vs-model NAME: how far the measured file is from the analytic model it was measured from
// (relative error of fr on the validation pairs, median binned by max(θi, θo)), at 450, 550
// and 650 nm: the part of the fit error that is the file's own (interpolation of the RGL
// tables, fr = stored/cosθo near the horizon).
int run_vs_model(const Args& a) {
  LoadOptions lo;
  BrdfPtr file = load_measured(a.file, lo);
  BrdfPtr model = make_model(a.vs_model, ModelParams::parse(a.params, "--param"));
  compress::ValidationSet vs = compress::make_validation_set(*file, 16384, compress::validation_seed(*file));
  std::vector<float> lam = {400.f, 450.f, 500.f, 600.f};
  const double deg = 180.0 / kPiD;
  std::vector<std::vector<float>> bins(9);
  std::vector<float> all;
  std::vector<float> f(lam.size()), m(lam.size());
  double meanf = 0;
  for (size_t p = 0; p < vs.size(); ++p) {
    file->eval(vs.wi[p], vs.wo[p], lam, f);
    meanf += f[1];
  }
  meanf /= double(vs.size());
  for (size_t p = 0; p < vs.size(); ++p) {
    file->eval(vs.wi[p], vs.wo[p], lam, f);
    model->eval(vs.wi[p], vs.wo[p], lam, m);
    double th = std::max(theta_of(vs.wi[p]), theta_of(vs.wo[p])) * deg;
    int k = std::clamp(int(th / 10), 0, 8);
    for (size_t b = 0; b < lam.size(); ++b) {
      float r = float(std::abs(f[b] - m[b]) / (std::abs(m[b]) + 1e-3 * meanf));
      bins[k].push_back(r);
      all.push_back(r);
    }
  }
  auto median = [](std::vector<float> v) {
    if (v.empty()) return 0.f;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf("file vs model %s: rel p50 %.3f (400/450/500/600 nm)\n  max th_io", a.vs_model.c_str(), median(all));
  for (int k = 0; k < 9; ++k) std::printf("  %d:%.3f", k * 10 + 5, median(bins[k]));
  std::printf("\n");
  return 0;
}

/// Run `f` in a child process (so each peak-memory figure is its own) and parse the JSON it
/// returns; an exception in the child becomes {"bench_error": what}.
nlohmann::json run_in_child(const std::function<std::string()>& f) {
  int fd[2];
  if (pipe(fd) != 0) return {{"bench_error", "pipe failed"}};
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::string out;
    try {
      out = f();
    } catch (const std::exception& e) {
      out = nlohmann::json{{"bench_error", e.what()}}.dump();
    }
    size_t off = 0;
    while (off < out.size()) {
      ssize_t n = write(fd[1], out.data() + off, out.size() - off);
      if (n <= 0) break;
      off += size_t(n);
    }
    close(fd[1]);
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[65536];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) text.append(buf, size_t(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return text.empty() ? nlohmann::json{{"bench_error", "child failed"}} : nlohmann::json::parse(text);
}

/// --scene: every preset fitted in a child process of its own into the run's fit cache (its
/// time and peak memory are that process's), then `facet run --frontier` on the scene, which
/// finds every fit in the cache and adds the image's compression error per preset.
int run_scene_frontier(const Args& a) {
  std::string presets;
  for (const auto& p : a.presets) presets += (presets.empty() ? "" : ",") + p;
  render::SceneOptions so;
  so.check_output = false;
  render::Scene scene = render::load_scene(a.scene, so);  // the film's range and the measured files
  const std::string cache = a.out + "/cache";
  std::printf("bench_fit --scene %s: presets %s, fits in %s, %d hardware threads\n", a.scene.c_str(), presets.c_str(),
              cache.c_str(), int(std::thread::hardware_concurrency()));
  for (const std::string& file : scene.measured_files())
    for (const std::string& preset : a.presets) {
      nlohmann::json j = run_in_child([&] {
        compress::CompressOptions co;
        co.preset = preset;
        co.lambda_min = scene.film.lambda_min;
        co.lambda_max = scene.film.lambda_max;
        co.cache_dir = cache;
        co.threads = a.threads;
        co.progress = false;
        compress::CachedFit f = compress::fit_cached(file, co);
        return nlohmann::json{{"reused", f.reused}, {"report", f.summary.to_json()}}.dump();
      });
      if (j.contains("bench_error")) {
        std::printf("%-8s ERROR %s\n", preset.c_str(), j["bench_error"].get<std::string>().c_str());
        return 1;
      }
      const compress::FitSummary r = compress::FitSummary::from_json(j.at("report"), "bench_fit's fit child");
      std::printf("%-8s %s: %s, %.1f s, peak %.0f MB, %llu B, %.0fx like for like, nrmse_cos %.4f\n", preset.c_str(),
                  file.c_str(), j["reused"].get<bool>() ? "in the cache" : "fitted", r.total_seconds,
                  r.peak_rss_mb, (unsigned long long)r.output_bytes, r.ratio, r.overall.nrmse);
    }
  analysis::RunOptions ro;
  ro.scene = a.scene;
  ro.out_dir = a.out;
  ro.cache_dir = cache;
  ro.frontier = presets;
  ro.threads = a.threads;
  ro.progress = false;
  nlohmann::json report = analysis::run_scene(ro);
  std::printf("\n%s\n(the whole report: %s/report.md; plots %s/frontier.png, %s/frontier_fit_time.png)\n",
              report["frontier_markdown"].get<std::string>().c_str(), a.out.c_str(), a.out.c_str(), a.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--cases") return run_cases();
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_fit: %s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (s == "--synthetic") a.synthetic = true;
    else if (s == "--diag") a.diag = true;
    else if (s == "--save") a.save = next();
    else if (s == "--wc-p") a.wc_p = std::stod(next());
    else if (s == "--vs-model") a.vs_model = next();
    else if (s == "--model") a.model = next();
    else if (s == "--narrowing") a.narrowing = std::stoi(next());
    else if (s == "--diffuse-shape") a.diffuse_shape = std::stoi(next());
    else if (s == "--log-floor") a.log_floor = std::stod(next());
    else if (s == "--param") a.params.push_back(next());
    else if (s == "--presets") a.presets = split(next());
    else if (s == "--scene") a.scene = next();
    else if (s == "--out") a.out = next();
    else if (s == "--threads") a.threads = std::stoi(next());
    else if (s == "--lambda-min") a.lmin = std::stof(next());
    else if (s == "--lambda-max") a.lmax = std::stof(next());
    else if (s == "--grid") for (auto& x : split(next())) a.grid.push_back(std::stoi(x));
    else if (s == "--bands") a.bands = std::stoi(next());
    else if (s == "--sqrt") a.sqrt_th = std::stoi(next());
    else if (s == "--sweeps") a.sweeps = std::stoi(next());
    else if (s == "--tol") a.tol = std::stod(next());
    else if (s == "--rank") a.rank = std::stoi(next());
    else if (s == "--warm") a.warm = std::stoi(next());
    else if (s == "--chains") a.chains = std::stoi(next());
    else if (s == "--lobes") a.lobes = std::stoi(next());
    else if (s == "--f-phi") a.f_phi = std::stoi(next());
    else if (s == "--rounds") a.rounds = std::stoi(next());
    else if (s == "--round-sweeps") a.round_sweeps = std::stoi(next());
    else if (s == "--wi-exp") a.wi_exp = std::stod(next());
    else if (s[0] != '-' && a.file.empty()) a.file = s;
    else {
      std::fprintf(stderr, "usage: bench_fit FILE|--synthetic [--presets paper,default] [--threads N] ...\n");
      return 2;
    }
  }
  if (!a.vs_model.empty() && !a.file.empty()) return run_vs_model(a);
  if (a.file.empty() && !a.synthetic && a.model.empty() && a.scene.empty()) {
    std::fprintf(stderr, "usage: bench_fit FILE|--synthetic [options]\n");
    return 2;
  }
  std::printf("bench_fit: %s, %d hardware threads\n",
              a.synthetic ? "SYNTHETIC Morpho-like input (not the RGL database file)"
              : !a.model.empty() ? ("ANALYTIC model " + a.model + " evaluated directly (not an RGL file)").c_str()
                                 : a.file.c_str(),
              int(std::thread::hardware_concurrency()));
  if (!a.scene.empty()) return run_scene_frontier(a);
  std::vector<nlohmann::json> results;
  for (const auto& preset : a.presets) {
    nlohmann::json j = run_in_child([&] { return run_one(a, preset); });
    if (j.contains("bench_error")) {
      std::printf("%-8s ERROR %s\n", preset.c_str(), j["bench_error"].get<std::string>().c_str());
      continue;
    }
    j["preset_run"] = preset;
    const auto& s = j["seconds"];
    const auto& e = j["error"]["overall"];
    const auto& g = j["error"]["grazing_above_80deg"];
    std::printf("%-8s bands %3d  resample %6.2fs  fit %6.2fs  basis+refit %5.2fs  total %6.2fs wall %6.2fs CPU  peak %6.0f MB\n",
                preset.c_str(), int(j["bands"]), double(s["resample"]), double(s["fit"]), double(s["basis"]),
                double(s["total"]), double(s["cpu"]), double(j["peak_rss_mb"]));
    std::printf("%-8s size %9llu B  ratio %8.1fx  rank %2d  nrmse %.4g  log-rmse %.4g  rel p50 %.4g p90 %.4g p99 %.4g\n",
                "", (unsigned long long)j["output_bytes"], double(j["compression_ratio"]), int(j["basis_rank"]),
                double(e["nrmse_cos"]), double(e["log_rmse"]), double(e["rel_p50"]), double(e["rel_p90"]),
                double(e["rel_p99"]));
    std::printf("%-8s >80deg nrmse %.4g log-rmse %.4g rel p50 %.4g | grid %s\n", "", double(g["nrmse_cos"]),
                double(g["log_rmse"]), double(g["rel_p50"]), j["grid"].get<std::string>().c_str());
    results.push_back(j);
  }
  // Each preset against the paper's configuration (or, without it, the first preset), in one run.
  const nlohmann::json* base = results.empty() ? nullptr : &results.front();
  for (const auto& r : results)
    if (r["preset_run"] == "paper") base = &r;
  for (const auto& d : results) {
    if (!base || &d == base) continue;
    const auto& p = *base;
    auto ratio = [](double x, double y) { return y != 0 ? x / y : 0.0; };
    std::printf("%s / %s: time %.2fx, size %.1fx smaller, nrmse %.3f, log-rmse %.3f, rel p50 %.3f, >80deg nrmse %.3f\n",
                d["preset_run"].get<std::string>().c_str(), p["preset_run"].get<std::string>().c_str(),
                ratio(double(d["seconds"]["total"]), double(p["seconds"]["total"])),
                ratio(double(p["output_bytes"]), double(d["output_bytes"])),
                ratio(double(d["error"]["overall"]["nrmse_cos"]), double(p["error"]["overall"]["nrmse_cos"])),
                ratio(double(d["error"]["overall"]["log_rmse"]), double(p["error"]["overall"]["log_rmse"])),
                ratio(double(d["error"]["overall"]["rel_p50"]), double(p["error"]["overall"]["rel_p50"])),
                ratio(double(d["error"]["grazing_above_80deg"]["nrmse_cos"]),
                      double(p["error"]["grazing_above_80deg"]["nrmse_cos"])));
  }
  return 0;
}
