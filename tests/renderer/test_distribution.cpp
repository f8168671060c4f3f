// The discrete distributions the lights sample from (renderer/lights/distribution.h): the
// alias table returns each index with its probability (a chi-square test over the bins,
// pooled as usual so that every expected count is ≥ 5), never a zero-weight index, and falls
// back to uniform for all-zero or non-finite weights; its bin choice from 32 random bits
// covers every bin of a table whose size is not a power of two.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "renderer/integrator/rng.h"
#include "renderer/lights/distribution.h"
#include "support/chi2.h"

using namespace facet;
using namespace facet::render;

namespace {
// p-value of Pearson's statistic for counts against probabilities (bins with an expected
// count below 5 pooled into one).
double chi2_p_value(const std::vector<uint64_t>& counts, const std::vector<double>& prob, uint64_t n) {
  double stat = 0, pooled_obs = 0, pooled_exp = 0;
  int dof = -1;
  for (size_t i = 0; i < counts.size(); ++i) {
    double e = prob[i] * double(n);
    if (e < 5) {
      pooled_obs += double(counts[i]);
      pooled_exp += e;
      continue;
    }
    stat += (counts[i] - e) * (counts[i] - e) / e;
    ++dof;
  }
  if (pooled_exp > 0) {
    stat += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
    ++dof;
  }
  return test::gamma_q(0.5 * dof, 0.5 * stat);
}
}  // namespace

TEST_CASE("alias table: every index with its probability, zero weights never") {
  // Weights over six orders of magnitude, zeros among them, and a size that is no power of two.
  std::vector<double> w(1000);
  for (size_t i = 0; i < w.size(); ++i) w[i] = (i % 7 == 3) ? 0.0 : std::pow(10.0, double(i % 13) / 2 - 3);
  w[17] = std::nan("");
  w[18] = -2.0;
  double total = 0;
  for (double x : w) total += (x > 0 && std::isfinite(x)) ? x : 0;
  AliasTable t(w);
  REQUIRE(t.size() == w.size());
  std::vector<double> prob(w.size());
  for (size_t i = 0; i < w.size(); ++i) {
    prob[i] = (w[i] > 0 && std::isfinite(w[i])) ? w[i] / total : 0.0;
    CHECK(t.probability(i) == Approx(prob[i]).margin(1e-9));
  }
  Pcg32 rng(21, 4);
  const uint64_t n = 4'000'000;
  std::vector<uint64_t> counts(w.size());
  for (uint64_t k = 0; k < n; ++k) ++counts[t.sample(rng.next(), rng.uniform())];
  for (size_t i = 0; i < w.size(); ++i)
    if (prob[i] == 0) CHECK(counts[i] == 0);
  // One test at α = 1 %: a false failure once in a hundred seeds — the seed is fixed.
  double p = chi2_p_value(counts, prob, n);
  INFO("p-value " << p);
  CHECK(p > 0.01);
}

TEST_CASE("alias table: all-zero weights are uniform, 32 bits reach every bin") {
  AliasTable zero(std::vector<double>(5, 0.0));
  for (size_t i = 0; i < 5; ++i) CHECK(zero.probability(i) == Approx(0.2));
  // A bin index from the top of (bits × n) / 2³²: bits = 0 and 2³² − 1 give the first and the
  // last bin, and every bin is reachable.
  AliasTable flat(std::vector<double>(3, 1.0));
  CHECK(flat.sample(0u, 0.5f) == 0u);
  CHECK(flat.sample(0xFFFFFFFFu, 0.5f) == 2u);
  std::set<uint32_t> seen;
  for (uint32_t b = 0; b < 64; ++b) seen.insert(flat.sample(b * 0x04000000u, 0.f));
  CHECK(seen.size() == 3);
}
