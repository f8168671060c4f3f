// Validation pairs fixed per input and the local bound (compress/metrics.h, issue 20 items 4
// and 5): the validation set depends on the reference alone, the same for every call, and its
// peak stratum finds the peaks of the data wherever they are (off the normal, anisotropic);
// check_local_bound passes good fits of smooth analytic models and flags a fit with one D
// entry out of line with its data, which the global bound (check_bound) cannot see.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "brdf/angles.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/compress.h"
#include "compress/metrics.h"
#include "compress/presets.h"
#include "compress/resample.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

namespace {

BrdfPtr make(const std::string& name, const std::vector<std::string>& kv) {
  return make_model(name, ModelParams::parse(kv, "test"));
}

// Band-averaged value at a pair (as the peak stratum weighs its candidates, without the cosines).
double value(const Brdf& b, const Vec3& wi, const Vec3& wo) {
  auto bands = b.bands();
  std::vector<float> v(bands.empty() ? 1 : bands.size());
  const float l550[1] = {550.f};
  if (bands.empty()) b.eval(wi, wo, l550, v);
  else b.eval_bands(wi, wo, v);
  double s = 0;
  for (float x : v) s += x;
  return s / double(v.size());
}

// A small grid, three bands, f32 without a basis: fast fits (test_fitter.cpp's fit_case).
GridSpec small_grid() { return make_grid(16, 8, 16, 16, 16, true); }
const std::vector<float> kBands = {450.f, 550.f, 650.f};

FitResult quick_fit(const Brdf& brdf, const GridSpec& grid) {
  static FitterOptions fo = [] {
    FitterOptions f = make_preset("default").fitter;
    f.progress = false;
    return f;
  }();
  FitOptions o;
  o.grid = &grid;
  o.fitter = &fo;
  o.progress = false;
  o.validation_pairs = 4000;
  o.wavelengths = kBands;
  o.precision = 0;
  o.max_rank = 0;
  o.g_max_rank = 0;
  return fit_brdf(brdf, o);
}

}  // namespace

TEST_CASE("validation pairs depend on the input alone: no model, the same pairs on every call") {
  // The signature takes no model: the pairs cannot depend on a fit.
  static_assert(std::is_same_v<decltype(&make_validation_set), ValidationSet (*)(const Brdf&, int, uint64_t)>);
  BrdfPtr g = make("ggx_conductor", {"metal=gold", "alpha_x=0.05", "alpha_y=0.3"});
  BrdfPtr g2 = make("ggx_conductor", {"metal=gold", "alpha_x=0.05", "alpha_y=0.3"});
  BrdfPtr other = make("ggx_conductor", {"metal=gold", "alpha=0.2"});
  CHECK(validation_seed(*g) == validation_seed(*g2));  // fixed per input
  CHECK(validation_seed(*g) != validation_seed(*other));
  // ... by what it holds, not by its description (a file's holds its path).
  test::EditedBrdf renamed(*g, [](const Vec3&, const Vec3&, float, float v) { return v; });
  REQUIRE(renamed.describe() != g->describe());
  CHECK(validation_seed(renamed) == validation_seed(*g));
  ValidationSet a = make_validation_set(*g, 4000, validation_seed(*g));
  ValidationSet b = make_validation_set(*g2, 4000, validation_seed(*g2));
  REQUIRE(a.size() == 4000);
  REQUIRE(b.size() == a.size());
  size_t same = 0;
  for (size_t p = 0; p < a.size(); ++p)
    same += a.wi[p].x == b.wi[p].x && a.wi[p].y == b.wi[p].y && a.wi[p].z == b.wi[p].z && a.wo[p].x == b.wo[p].x &&
            a.wo[p].y == b.wo[p].y && a.wo[p].z == b.wo[p].z && a.stratum[p] == b.stratum[p];
  CHECK(same == a.size());
  // Each stratum a quarter.
  size_t count[4] = {};
  for (Stratum s : a.stratum) ++count[int(s)];
  for (size_t c : count) CHECK(c == 1000);
  // Another seed, other pairs.
  ValidationSet c = make_validation_set(*g, 4000, validation_seed(*g) + 1);
  size_t differ = 0;
  for (size_t p = 0; p < a.size(); ++p) differ += a.wi[p].x != c.wi[p].x || a.wo[p].x != c.wo[p].x;
  CHECK(differ > a.size() / 2);
  // Two fits of the same input with different presets are scored on the same pairs: the
  // number of pairs in each class, which the pairs alone decide, agrees.
  GridSpec g1 = small_grid(), g2s = make_grid(12, 6, 12, 8, 12, true);
  FitResult r1 = quick_fit(*g, g1), r2 = quick_fit(*g, g2s);
  CHECK(r1.report.errors.peak.count == r2.report.errors.peak.count);
  CHECK(r1.report.errors.grazing.count == r2.report.errors.grazing.count);
  CHECK(r1.report.errors.rest.count == r2.report.errors.rest.count);
}

TEST_CASE("the peak stratum finds the data's peaks: anisotropic and off the normal") {
  SECTION("an anisotropic GGX conductor, alpha_x = 0.05, alpha_y = 0.3") {
    // Values as the stratum weighs them, fr·cos θi·cos θo (toward grazing fr alone grows as
    // 1/(cos θi cos θo) along the mirror directions; the grazing stratum is for those).
    BrdfPtr g = make("ggx_conductor", {"metal=gold", "alpha_x=0.05", "alpha_y=0.3"});
    ValidationSet v = make_validation_set(*g, 8000, validation_seed(*g));
    double mx = 0;
    std::vector<double> peak, uniform, sampler;
    for (size_t p = 0; p < v.size(); ++p) {
      double f = value(*g, v.wi[p], v.wo[p]) * v.wi[p].z * v.wo[p].z;
      mx = std::max(mx, f);
      if (v.stratum[p] == Stratum::Peak) peak.push_back(f);
      if (v.stratum[p] == Stratum::Uniform) uniform.push_back(f);
      if (v.stratum[p] == Stratum::Sampler) sampler.push_back(f);
    }
    auto frac = [&](const std::vector<double>& x, double t) {
      size_t n = 0;
      for (double f : x) n += f >= t * mx;
      return double(n) / double(x.size());
    };
    // The lobe's maximum: D(0)·F·G/4 ≈ 0.9/(4π·0.05·0.3) ≈ 4.8 at normal incidence.
    INFO("max fr cos cos found " << mx << "; above 0.1 / 0.5 of it: peak stratum " << frac(peak, 0.1) << " / "
                                 << frac(peak, 0.5) << ", sampler " << frac(sampler, 0.1) << " / "
                                 << frac(sampler, 0.5) << ", uniform " << frac(uniform, 0.1) << " / "
                                 << frac(uniform, 0.5));
    std::printf("peak stratum of an anisotropic GGX (0.05, 0.3): max fr cos cos %.3f; above 0.1 / 0.5 of it: peak "
                "%.3f / %.3f, sampler %.3f / %.3f, uniform %.3f / %.3f\n",
                mx, frac(peak, 0.1), frac(peak, 0.5), frac(sampler, 0.1), frac(sampler, 0.5), frac(uniform, 0.1),
                frac(uniform, 0.5));
    CHECK(mx > 4.0);
    CHECK(frac(peak, 0.1) > 0.4);
    CHECK(frac(peak, 0.5) > 0.2);
    CHECK(frac(uniform, 0.1) < 0.05);  // what a set without the peak stratum would see
  }
  SECTION("a lobe about a normal tilted 40 degrees from the surface's") {
    // A GGX-shaped lobe (α = 0.1) about n' = (sin 40°, 0, cos 40°) over a dim diffuse base:
    // half vectors near n' lie beyond the MERL-binned half's θh < 22.5°, so only the pairs
    // drawn from the data themselves can find it.
    test::TestGgx base;
    const Vec3 n{std::sin(40.f * kPi / 180.f), 0.f, std::cos(40.f * kPi / 180.f)};
    const double a2 = 0.01;
    test::EditedBrdf tilted(base, [n, a2](const Vec3& wi, const Vec3& wo, float, float) {
      if (!(wi.z > 0 && wo.z > 0)) return 0.f;
      Vec3 h = normalize(wi + wo);
      double c = std::max(0.f, dot(h, n)), d = c * c * (a2 - 1) + 1;
      return float(0.02 * kInvPi + a2 / (kPiD * d * d) / 4.0);
    });
    ValidationSet v = make_validation_set(tilted, 8000, validation_seed(tilted));
    size_t near = 0, peak = 0;
    for (size_t p = 0; p < v.size(); ++p) {
      if (v.stratum[p] != Stratum::Peak) continue;
      ++peak;
      Vec3 h = normalize(v.wi[p] + v.wo[p]);
      near += dot(h, n) > std::cos(10.f * kPi / 180.f);
    }
    INFO(near << " of " << peak << " peak pairs have h within 10 deg of the tilted normal");
    std::printf("tilted lobe: %zu of %zu peak pairs have h within 10 deg of the lobe's normal\n", near, peak);
    CHECK(double(near) / double(peak) > 0.25);
  }
}

TEST_CASE("check_local_bound: data of the model's own form are within their nodes") {
  // A factored model generates the data; the model itself, checked against them, exceeds the
  // data's local maximum only by the variation of G(θi)·G(θo)/(cos θi cos θo) over a cell.
  // At the grid nodes themselves the model is its data exactly: ratio <= 1.
  GridSpec grid = small_grid();
  FactoredModel m;
  m.grid = grid;
  m.wavelengths = {550.f};
  BandTables t;
  t.rho_d = 0.05f;
  t.rho_s = 0.8f;
  for (int i = 0; i < grid.theta_h.n; ++i)
    for (int j = 0; j < grid.phi_h.n; ++j)
      t.D.push_back(float((2.0 + std::cos(2 * grid.phi_h.node(j)) * 0.5) * std::exp(-3 * grid.theta_h.node(i)) + 0.1));
  for (int i = 0; i < grid.theta_d.n; ++i) t.F.push_back(float(1.0 + 0.5 * std::pow(grid.theta_d.node(i) / (kPi / 2), 3)));
  for (int i = 0; i < grid.g.n; ++i)
    t.G.push_back(i == grid.g.n - 1 ? 0.f : float(std::cos(grid.g.node(i)) * (1.0 - 0.2 * grid.g.node(i))));
  m.bands.push_back(t);
  FactoredBrdf gen(m);
  Resampled data = resample(gen, grid, {}, false);
  ValidationSet nodes;
  for (size_t j = 0; j < data.samples.size(); j += 3) {
    nodes.wi.push_back(data.samples.wi[j]);
    nodes.wo.push_back(data.samples.wo[j]);
    nodes.stratum.push_back(Stratum::Uniform);
  }
  LocalBoundCheck at_nodes = check_local_bound(gen, data, nodes);
  INFO("at the nodes: " << at_nodes.max_ratio << " over " << at_nodes.checked);
  CHECK(at_nodes.checked > nodes.size() * 8 / 10);  // the rest: nodes in cells that reach past 89.43°
  CHECK(at_nodes.max_ratio <= 1.0 + 1e-5);
  ValidationSet vs = make_validation_set(gen, 8000, validation_seed(gen));
  LocalBoundCheck off = check_local_bound(gen, data, vs);
  std::printf("local bound, the generating factored model off the nodes: %.4f (%llu checked)\n", off.max_ratio,
              (unsigned long long)off.checked);
  INFO("off the nodes: " << off.max_ratio << " (theta_i " << std::acos(off.wi.z) * 180 / kPi << ", theta_o "
                         << std::acos(off.wo.z) * 180 / kPi << ")");
  CHECK(off.checked > vs.size() * 6 / 10);
  CHECK(off.ok());
  CHECK(off.over == 0);
}

TEST_CASE("check_local_bound: good fits of smooth analytic models pass") {
  GridSpec grid = small_grid();
  struct Case {
    const char* name;
    BrdfPtr brdf;
  };
  std::vector<Case> cases = {
      {"GGX gold alpha 0.2", make("ggx_conductor", {"metal=gold", "alpha=0.2"})},
      {"GGX gold alpha_x 0.05 alpha_y 0.3", make("ggx_conductor", {"metal=gold", "alpha_x=0.05", "alpha_y=0.3"})},
      {"Beckmann silver alpha 0.3", make("beckmann_conductor", {"metal=silver", "alpha=0.3"})},
      {"GGX silver alpha 0.02", make("ggx_conductor", {"metal=silver", "alpha=0.02"})},
      {"GGX dielectric alpha 0.15", make("ggx_dielectric", {"alpha=0.15"})},
      {"Lambertian albedo 0.5", make("lambertian", {"albedo=0.5"})},
  };
  for (const Case& c : cases) {
    FitResult r = quick_fit(*c.brdf, grid);
    const LocalBoundCheck& lb = r.report.local_bound;
    std::printf("local bound, good fit of %s: %.4f (band %d, theta_i %.1f, theta_o %.1f: %.4g over %.4g + %.3g), "
                "%llu over of %llu; global %.4f\n",
                c.name, lb.max_ratio, lb.band, std::acos(lb.wi.z) * 180 / kPi, std::acos(lb.wo.z) * 180 / kPi,
                double(lb.model), double(lb.local_max), double(lb.floor), (unsigned long long)lb.over,
                (unsigned long long)lb.checked, r.report.bound.max_ratio);
    INFO(c.name << ": local ratio " << lb.max_ratio << " at theta_i " << std::acos(lb.wi.z) * 180 / kPi
                << ", theta_o " << std::acos(lb.wo.z) * 180 / kPi);
    CHECK(r.report.bound_checked);
    CHECK(lb.checked > 3 * 4000 * 6 / 10);  // the rest: cells with a corner beyond 89.43° or the horizon
    CHECK(lb.ok());
    CHECK(lb.over == 0);
    // In the report: JSON and text.
    auto j = r.report.to_json(false);
    REQUIRE(j.contains("local_bound"));
    CHECK(j["local_bound"]["max_ratio"].get<double>() == lb.max_ratio);
    CHECK(j["local_bound"]["ok"].get<bool>());
    CHECK(r.report.text().find("local bound") != std::string::npos);
  }
}

TEST_CASE("check_local_bound flags a D entry out of line with its data, which the global bound cannot see") {
  // A good fit of a GGX lobe, then one D entry in the middle of the θh range (where the lobe is
  // far below its peak) multiplied by 30 in one band. The global check compares the model with
  // the band's largest value anywhere (2x allowed, and the file clamps there): 30 times a value
  // far below the peak stays under it. The local check compares with the data at the nodes
  // around each pair: 30 times the data there.
  test::TestGgx g;
  g.ax = g.ay = 0.2f;
  GridSpec grid = small_grid();
  FitResult r = quick_fit(g, grid);
  REQUIRE(r.report.local_bound.ok());
  REQUIRE(r.report.bound.ok());
  FactoredModel broken = r.model;  // clamped at 2x the band's data max, as shipped
  const int ih = grid.theta_h.n / 2, jh = 0;
  const size_t band = 1;
  broken.bands[band].D[size_t(ih) * grid.phi_h.n + jh] *= 30.f;
  FactoredBrdf bad(broken);
  Resampled data = resample(g, grid, kBands, false);
  ValidationSet vs = make_validation_set(g, 4000, validation_seed(g));
  std::vector<float> mx;
  for (const auto& b : r.report.bands) mx.push_back(b.data_max);
  BoundCheck global = check_bound(bad, mx, vs);
  LocalBoundCheck local = check_local_bound(bad, data, vs);
  LocalBoundCheck good = check_local_bound(*r.brdf, data, vs);
  std::printf("broken fit (D[theta_h node %d = %.1f deg] x 30, band %zu): local %.3f (%llu over of %llu), "
              "global %.3f (%llu over); the good fit: local %.3f\n",
              ih, grid.theta_h.node(ih) * 180 / kPiD, band, local.max_ratio, (unsigned long long)local.over,
              (unsigned long long)local.checked, global.max_ratio, (unsigned long long)global.over, good.max_ratio);
  INFO("local " << local.max_ratio << " (" << local.over << " over), global " << global.max_ratio);
  // The old check passes the broken model ...
  CHECK(global.ok());
  CHECK(global.over == 0);
  CHECK(check_bound(bad, mx, grazing_mirror_pairs(20000)).ok());
  // ... the local one flags it, in the band broken, at a pair whose half vector is near the node.
  CHECK_FALSE(local.ok());
  CHECK(local.max_ratio > 10);
  CHECK(local.over > 10);
  CHECK(local.band == int(band));
  HalfDiff a = dirs_to_half_diff(local.wi, local.wo);
  Lerp l = grid.theta_h.lerp(a.theta_h);
  CHECK((l.i0 == ih || l.i1 == ih));
  // The same fit unbroken passes, and with fr_max lifted the broken one fails the same way.
  CHECK(good.ok());
  for (auto& b : broken.bands) b.fr_max = std::numeric_limits<float>::infinity();
  CHECK(check_local_bound(FactoredBrdf(broken), data, vs).max_ratio == Approx(local.max_ratio).epsilon(1e-6));
}
