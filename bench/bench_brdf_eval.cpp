// Benchmark of the RGL measured-BRDF path (issue 2): virtual acquisition time of the `database`
// preset (anisotropic, spectral), file size and load time of that file, evaluations per second
// of fr at four wavelengths for the measured material and for the analytic model it was
// measured from, and the relative error of the measured material against the model (median
// and 99th percentile over random direction pairs) at the `database` and `small` presets —
// for the chosen model and for a rough GGX.
//
//   bench_brdf_eval [--model NAME] [--param k=v ...] [--file PATH.bsdf] [--pairs N]
// The model defaults to "morpho"; if the registry does not know the name, the test-only
// anisotropic GGX of tests/brdf/rgl_test_models.h stands in. The file is generated if missing.
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/sampling.h"
#include "brdf/util/error.h"
#include "tests/brdf/rgl_test_models.h"

using namespace facet;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Evaluations of fr at four wavelengths per second, on one thread and on all threads.
std::pair<double, double> evals_per_second(const Brdf& brdf, const std::vector<Vec3>& wi,
                                           const std::vector<Vec3>& wo) {
  const float lambda[4] = {455.f, 530.f, 605.f, 680.f};
  auto run = [&](size_t begin, size_t end) {
    float out[4], acc = 0;
    for (size_t i = begin; i < end; ++i) {
      brdf.eval(wi[i], wo[i], lambda, out);
      acc += out[0] + out[3];
    }
    return acc;
  };
  volatile float sink = 0;
  auto t0 = Clock::now();
  sink = sink + run(0, wi.size());
  double single = wi.size() / seconds_since(t0);
  t0 = Clock::now();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, wi.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) { sink = sink + run(r.begin(), r.end()); });
  double all = wi.size() / seconds_since(t0);
  return {single, all};
}

void print_error(const char* what, const Brdf& measured, const Brdf& model, int pairs) {
  auto e = test::relative_error(measured, model, pairs, {455.f, 530.f, 605.f, 680.f}, 7);
  auto e80 = test::relative_error(measured, model, pairs, {455.f, 530.f, 605.f, 680.f}, 7,
                                  std::cos(80.f * kPi / 180.f));
  std::printf("  %-34s median %.4f%%  p99 %.3f%%   (theta <= 80 deg: median %.4f%%  p99 %.3f%%)\n",
              what, 100 * e.median, 100 * e.p99, 100 * e80.median, 100 * e80.p99);
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_name = "morpho", file;
  std::vector<std::string> params;
  int pairs = 200000;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_brdf_eval: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--model") model_name = next();
    else if (a == "--param") params.push_back(next());
    else if (a == "--file") file = next();
    else if (a == "--pairs") pairs = std::stoi(next());
    else {
      std::fprintf(stderr, "usage: bench_brdf_eval [--model NAME] [--param k=v ...] "
                           "[--file PATH.bsdf] [--pairs N]\n");
      return 2;
    }
  }
  try {
    BrdfPtr model;
    bool known = false;
    for (const auto& m : list_models()) known = known || m.name == model_name;
    if (known) {
      model = make_model(model_name, ModelParams::parse(params, "--param"));
    } else {
      std::printf("model '%s' is not registered; using the test anisotropic GGX (0.3 x 0.15)\n",
                  model_name.c_str());
      model_name = "test_ggx";
      model = std::make_shared<test::TestAnisoGgx>(0.3f, 0.15f);
    }
    if (file.empty()) file = "bench_" + model_name + "_database_aniso.bsdf";
    std::printf("machine: %d hardware threads\nmodel: %s\n", tbb::info::default_concurrency(),
                model->describe().c_str());

    AcquisitionSettings db = acquisition_preset("database", false, false);
    db.progress = false;
    db.description = "bench_brdf_eval: " + model->describe() + ", preset database";
    if (!std::filesystem::exists(file)) {
      auto t0 = Clock::now();
      RglTables t = acquire_rgl(*model, db);
      double acq = seconds_since(t0);
      write_rgl_file(file, t);
      std::printf("acquisition (database, anisotropic, spectral): %.2f s on %d threads\n", acq,
                  tbb::info::default_concurrency());
    } else {
      std::printf("using existing %s (delete it to time the acquisition)\n", file.c_str());
    }
    std::printf("file: %s, %.1f MB\n", file.c_str(), std::filesystem::file_size(file) / 1e6);

    double best = 1e30, first = 0;
    BrdfPtr measured;
    for (int rep = 0; rep < 3; ++rep) {
      measured.reset();
      auto t0 = Clock::now();
      measured = load_rgl(file, {});
      double s = seconds_since(t0);
      if (rep == 0) first = s;
      best = std::min(best, s);
    }
    std::printf("load: %.3f s first, %.3f s best of 3 (page cache warm); %.1f MB held\n", first,
                best, static_cast<const RglBrdf&>(*measured).memory_bytes() / 1e6);

    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    const size_t n = 1'000'000;
    std::vector<Vec3> wi(n), wo(n);
    for (size_t i = 0; i < n; ++i) {
      wi[i] = sample_uniform_hemisphere({uni(rng), uni(rng)});
      wo[i] = sample_uniform_hemisphere({uni(rng), uni(rng)});
    }
    auto [m1, mall] = evals_per_second(*measured, wi, wo);
    auto [a1, aall] = evals_per_second(*model, wi, wo);
    std::printf("evals/s of fr at 4 wavelengths: measured %.2fM (1 thread), %.2fM (all); "
                "analytic %.2fM (1 thread), %.2fM (all)\n",
                m1 / 1e6, mall / 1e6, a1 / 1e6, aall / 1e6);

    std::printf("relative error of fr vs the model, %d random pairs x 4 wavelengths:\n", pairs);
    print_error((model_name + " database").c_str(), *measured, *model, pairs);
    AcquisitionSettings sm = acquisition_preset("small", false, false);
    sm.progress = false;
    RglBrdf small(acquire_rgl(*model, sm), "small");
    print_error((model_name + " small").c_str(), small, *model, pairs);

    test::TestAnisoGgx rough(0.5f, 0.5f);
    auto t0 = Clock::now();
    RglBrdf rough_db(acquire_rgl(rough, db), "rough GGX database");
    double acq = seconds_since(t0);
    print_error("rough GGX (alpha 0.5) database", rough_db, rough, pairs);
    RglBrdf rough_sm(acquire_rgl(rough, sm), "rough GGX small");
    print_error("rough GGX (alpha 0.5) small", rough_sm, rough, pairs);
    std::printf("acquisition of the rough GGX at database: %.2f s\n", acq);
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_brdf_eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
