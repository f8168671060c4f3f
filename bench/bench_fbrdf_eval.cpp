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
#include <random>
#include <string>
#include <vector>

#include "brdf/sampling.h"
#include "compress/compress.h"

using namespace facet;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int pairs = 1 << 20, rounds = 5;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--pairs" && i + 1 < argc) pairs = std::stoi(argv[++i]);
    else if (a == "--rounds" && i + 1 < argc) rounds = std::stoi(argv[++i]);
    else files.push_back(a);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: bench_fbrdf_eval A.fbrdf [B.fbrdf ...] [--pairs N] [--rounds R]\n");
    return 2;
  }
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
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(0.f, 0.99999994f), L(400.f, 700.f);
  std::vector<Vec3> wi(static_cast<size_t>(pairs)), wo(static_cast<size_t>(pairs));
  std::vector<float> lambda(static_cast<size_t>(pairs) * 4);
  for (int p = 0; p < pairs; ++p) {
    wi[size_t(p)] = sample_cosine_hemisphere({U(rng), U(rng)});
    wo[size_t(p)] = sample_cosine_hemisphere({U(rng), U(rng)});
    for (int k = 0; k < 4; ++k) lambda[size_t(p) * 4 + k] = L(rng);
  }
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
