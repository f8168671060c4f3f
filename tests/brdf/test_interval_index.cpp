// IntervalIndex (brdf/util/interval_index.h) against the binary search it replaces
// (find_interval of brdf/rgl/warp2d.h): the same interval for every query — evenly and unevenly
// spaced lists, repeated values, two values, at every value and one float either side of it,
// beyond both ends, NaN and infinities.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "brdf/rgl/warp2d.h"
#include "brdf/util/interval_index.h"

using namespace facet;

namespace {

uint32_t by_search(const std::vector<float>& v, float x) {
  return find_interval(uint32_t(v.size()), [&](uint32_t k) { return v[k] <= x; });
}

}  // namespace

TEST_CASE("IntervalIndex finds the interval the binary search finds", "[brdf]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<std::vector<float>> lists;
  {
    std::vector<float> even;  // a database file's bands: 360-1000 nm, 195 of them
    for (int i = 0; i < 195; ++i) even.push_back(360.f + 640.f * float(i) / 194.f);
    lists.push_back(even);
  }
  lists.push_back({400.f, 700.f});
  lists.push_back({-3.14159265f, -1.f, -0.2f, 0.f, 0.001f, 2.5f, 3.14159265f});  // uneven
  lists.push_back({0.f, 0.5f, 0.5f, 0.5f, 1.f, 1.f, 2.f});                       // repeated
  for (int r = 0; r < 20; ++r) {
    std::vector<float> v{u(rng)};
    int n = 2 + int(u(rng) * 60);
    for (int i = 1; i < n; ++i) v.push_back(v.back() + (u(rng) < 0.1f ? 0.f : std::pow(u(rng), 4.f)));
    lists.push_back(v);
  }
  const float inf = std::numeric_limits<float>::infinity();
  for (const auto& v : lists) {
    IntervalIndex index(v);
    std::vector<float> queries{std::nanf(""), inf, -inf, v.front() - 1.f, v.back() + 1.f};
    for (float x : v) {
      queries.push_back(x);
      queries.push_back(std::nextafter(x, -inf));
      queries.push_back(std::nextafter(x, inf));
    }
    for (int i = 0; i < 2000; ++i) queries.push_back(v.front() + (v.back() - v.front()) * (1.2f * u(rng) - 0.1f));
    for (float x : queries) {
      INFO("list of " << v.size() << " from " << v.front() << " to " << v.back() << ", x = " << x);
      REQUIRE(index.interval(x) == by_search(v, x));
    }
  }
  // One value: the only interval there is.
  CHECK(IntervalIndex(std::vector<float>{1.f}).interval(5.f) == 0);
}

// The factored model's half-vector sampler (compress/factored_model.cpp) picks its cell with
// an IntervalIndex over (0, cdf...): the interval holding x must be std::upper_bound's cell
// (the first whose CDF exceeds x), capped at the last, for CDFs with runs of empty cells (flat
// stretches, as a lobe's zero cells give) and one dominant cell.
TEST_CASE("IntervalIndex over a CDF with 0 in front gives upper_bound's cell", "[brdf]") {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int r = 0; r < 30; ++r) {
    const int n = 2 + int(u(rng) * 3000);
    std::vector<double> w(size_t(n), 0.0);
    for (auto& x : w) x = u(rng) < 0.6f ? 0.0 : std::pow(double(u(rng)), 8.0);
    w[size_t(u(rng) * float(n - 1))] += r % 3 == 0 ? 1e4 : 1.0;  // a peak
    double total = 0;
    for (double x : w) total += x;
    std::vector<float> cdf(w.size());
    double acc = 0;
    for (size_t k = 0; k < w.size(); ++k) cdf[k] = float((acc += w[k]) / total);
    cdf.back() = 1.f;
    std::vector<float> with_zero(cdf.size() + 1, 0.f);
    std::copy(cdf.begin(), cdf.end(), with_zero.begin() + 1);
    IntervalIndex index(with_zero);
    std::vector<float> queries{0.f, 0.99999994f};
    for (float c : cdf) {
      queries.push_back(c);
      queries.push_back(std::nextafter(c, 0.f));
      queries.push_back(std::min(0.99999994f, std::nextafter(c, 1.f)));
    }
    for (int i = 0; i < 5000; ++i) queries.push_back(std::min(0.99999994f, u(rng)));
    for (float x : queries) {
      size_t expected = std::min(size_t(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin()), cdf.size() - 1);
      INFO(n << " cells, x = " << x);
      REQUIRE(index.interval(x) == expected);
    }
  }
}
