// Benchmark of the standalone reader sdk/fbrdf.h (format versions 1-4) against facet's own
// compressed model (facet::compress::FactoredBrdf): ns per evaluation of fr at four
// wavelengths, one thread, the same random direction pairs and wavelengths for both, per file
// given, and the ratio header / facet (issue 21's target: at most 1.5). The two are timed in
// alternating rounds and each one's best round kept (the machines are shared and noisy). Before
// timing, every value of the two is compared: the count that differ (bit for bit) is printed.
//
//   bench_sdk_eval A.fbrdf [B.fbrdf ...] [--pairs N] [--rounds R]
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/eval_bench.h"
#include "compress/compress.h"
#include "sdk/fbrdf.h"

using namespace facet;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const bench::EvalBenchArgs args = bench::parse_eval_bench_args(argc, argv, "bench_sdk_eval");
  const int pairs = args.pairs, rounds = args.rounds;
  const size_t n = size_t(pairs);
  const bench::EvalPairs input = bench::random_eval_pairs(n);
  const std::vector<Vec3>&wi = input.wi, &wo = input.wo;
  const std::vector<float>& lambda = input.lambda;
  std::vector<fbrdf::Vec3> swi(n), swo(n);
  for (size_t p = 0; p < n; ++p) {
    swi[p] = {wi[p].x, wi[p].y, wi[p].z};
    swo[p] = {wo[p].x, wo[p].y, wo[p].z};
  }
  std::printf("bench_sdk_eval: %d pairs, 4 wavelengths each, one thread, best of %d rounds\n", pairs, rounds);
  for (const auto& f : args.files) {
    std::shared_ptr<const Brdf> facet_model;
    std::unique_ptr<fbrdf::Material> header;
    try {
      facet_model = compress::load_fbrdf(f);
      header = std::make_unique<fbrdf::Material>(f);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_sdk_eval: %s\n", e.what());
      return 1;
    }
    // Before timing: the two agree value by value (bit for bit, as tests/sdk holds them).
    size_t differ = 0;
    for (size_t p = 0; p < n; ++p) {
      float a[4], b[4];
      facet_model->eval(wi[p], wo[p], std::span<const float>(&lambda[p * 4], 4), a);
      header->eval(swi[p], swo[p], &lambda[p * 4], b, 4);
      for (int k = 0; k < 4; ++k) differ += a[k] != b[k];
    }
    double best_facet = 1e30, best_header = 1e30, sum_facet = 0, sum_header = 0;
    for (int r = 0; r < rounds; ++r) {
      float out[4];
      double sink = 0;
      auto t0 = Clock::now();
      for (size_t p = 0; p < size_t(pairs); ++p) {
        facet_model->eval(wi[p], wo[p], std::span<const float>(&lambda[p * 4], 4), out);
        sink += out[0] + out[3];
      }
      best_facet = std::min(best_facet, std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / pairs);
      sum_facet = sink;
      sink = 0;
      t0 = Clock::now();
      for (size_t p = 0; p < size_t(pairs); ++p) {
        header->eval(swi[p], swo[p], &lambda[p * 4], out, 4);
        sink += out[0] + out[3];
      }
      best_header = std::min(best_header, std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / pairs);
      sum_header = sink;
    }
    std::printf("%-36s %2d lobes %3d bands  facet %6.1f ns/eval  header %6.1f ns/eval  %.2fx  (%zu of %zu values differ%s)\n",
                f.c_str(), header->lobes(), header->bands(), best_facet, best_header, best_header / best_facet, differ,
                4 * n, sum_facet == sum_header ? "" : "; checksums DIFFER");
  }
  return 0;
}
