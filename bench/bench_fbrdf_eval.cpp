// Benchmark of the compressed material's evaluation (issue 20's target: a model of several
// lobes costs at most 2x the one-lobe model per evaluation, so a compressed render stays faster
// than a measured one): ns per evaluation of fr at four wavelengths, one thread, on the same
// random direction pairs, for each .fbrdf given — their lobes, size and the ratio to the first
// file measured in the same run (give the one-lobe file first). Each file is timed in several
// alternating rounds and its best round kept (the machines are shared and noisy).
//
//   bench_fbrdf_eval A.fbrdf [B.fbrdf ...] [--pairs N] [--rounds R]
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/eval_bench.h"
#include "compress/compress.h"

using namespace facet;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const bench::EvalBenchArgs args = bench::parse_eval_bench_args(argc, argv, "bench_fbrdf_eval");
  const std::vector<std::string>& files = args.files;
  const int pairs = args.pairs, rounds = args.rounds;
  std::vector<std::shared_ptr<const Brdf>> models;
  std::vector<compress::FbrdfContents> info;
  try {
    for (const auto& f : files) {
      info.push_back(compress::read_fbrdf(f));
      models.push_back(compress::load_fbrdf(f));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fbrdf_eval: %s\n", e.what());
    return 1;
  }
  const bench::EvalPairs input = bench::random_eval_pairs(size_t(pairs));
  const std::vector<Vec3>&wi = input.wi, &wo = input.wo;
  const std::vector<float>& lambda = input.lambda;
  std::vector<double> best(files.size(), 1e30);
  double sink = 0;
  for (int r = 0; r < rounds; ++r)
    for (size_t m = 0; m < models.size(); ++m) {
      float out[4];
      auto t0 = Clock::now();
      for (int p = 0; p < pairs; ++p) {
        models[m]->eval(wi[size_t(p)], wo[size_t(p)], std::span<const float>(&lambda[size_t(p) * 4], 4), out);
        sink += out[0];
      }
      double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / pairs;
      best[m] = std::min(best[m], ns);
    }
  std::printf("bench_fbrdf_eval: %d pairs, 4 wavelengths each, one thread, best of %d rounds (checksum %.3g)\n", pairs,
              rounds, sink);
  for (size_t m = 0; m < files.size(); ++m)
    std::printf("%-40s %2zu lobes %9llu B  %7.1f ns/eval  %.2fx the first\n", files[m].c_str(), info[m].model.lobes(),
                (unsigned long long)info[m].file_bytes, best[m], best[m] / best[0]);
  return 0;
}
