// Benchmark of the compressed material's evaluation (issue 20's target: a model of several
// lobes costs at most 2x the one-lobe model per evaluation, so a compressed render stays faster
// than a measured one): ns per evaluation of fr at four wavelengths, one thread, on the same
// random direction pairs, for each .fbrdf given — their lobes, size and the ratio to the first
// file measured in the same run (give the one-lobe file first). Any other material file facet
// reads can be given beside them — the measured file, a corrected fit (compress/corrected_fit.h,
// which evaluates as RGL tables), a spectral pack — to time the same pairs against it. Each file
// is timed in several alternating rounds and its best round kept (the machines are shared and
// noisy).
//
//   bench_fbrdf_eval A.fbrdf [B.fbrdf | FILE ...] [--pairs N] [--rounds R]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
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
  std::vector<std::optional<compress::FbrdfContents>> info;  // none: not an .fbrdf
  try {
    for (const auto& f : files) {
      info.push_back(compress::is_fbrdf(f) ? std::optional(compress::read_fbrdf(f)) : std::nullopt);
      models.push_back(compress::load_material_file(f));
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
  for (size_t m = 0; m < files.size(); ++m) {
    const std::string lobes = info[m] ? std::to_string(info[m]->model.lobes()) + " lobes" : "(not .fbrdf)";
    std::printf("%-40s %-13s %9llu B  %7.1f ns/eval  %.2fx the first\n", files[m].c_str(), lobes.c_str(),
                (unsigned long long)std::filesystem::file_size(files[m]), best[m], best[m] / best[0]);
  }
  return 0;
}
