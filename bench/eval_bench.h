// What the evaluation benchmarks (bench_fbrdf_eval, bench_sdk_eval) share: their command line
// (`NAME A.fbrdf [B.fbrdf ...] [--pairs N] [--rounds R]`) and their inputs, the same random
// direction pairs (cosine-weighted, seed 7) and four wavelengths per pair in 400-700 nm, so
// that the two benchmarks time the same evaluations.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "brdf/sampling.h"

namespace facet::bench {

struct EvalBenchArgs {
  std::vector<std::string> files;
  int pairs = 1 << 20, rounds = 5;
};

/// The command line; prints the usage (or what was wrong) and exits with status 2 when no file
/// is given or a count is not a positive number.
inline EvalBenchArgs parse_eval_bench_args(int argc, char** argv, const char* name) {
  EvalBenchArgs a;
  auto count = [&](int& i, const std::string& option) {
    const char* s = i + 1 < argc ? argv[++i] : "";
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || *end != '\0' || v <= 0 || v > 1 << 30) {
      std::fprintf(stderr, "%s: %s '%s': expected a positive number\n", name, option.c_str(), s);
      std::exit(2);
    }
    return int(v);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--pairs") a.pairs = count(i, s);
    else if (s == "--rounds") a.rounds = count(i, s);
    else a.files.push_back(s);
  }
  if (a.files.empty()) {
    std::fprintf(stderr, "usage: %s A.fbrdf [B.fbrdf ...] [--pairs N] [--rounds R]\n", name);
    std::exit(2);
  }
  return a;
}

/// The benchmarks' inputs: `n` direction pairs and 4 wavelengths per pair (lambda[4 p + k]).
struct EvalPairs {
  std::vector<Vec3> wi, wo;
  std::vector<float> lambda;
};

inline EvalPairs random_eval_pairs(size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(0.f, 0.99999994f), L(400.f, 700.f);
  EvalPairs e{std::vector<Vec3>(n), std::vector<Vec3>(n), std::vector<float>(n * 4)};
  for (size_t p = 0; p < n; ++p) {
    e.wi[p] = sample_cosine_hemisphere({U(rng), U(rng)});
    e.wo[p] = sample_cosine_hemisphere({U(rng), U(rng)});
    for (int k = 0; k < 4; ++k) e.lambda[p * 4 + k] = L(rng);
  }
  return e;
}

}  // namespace facet::bench
