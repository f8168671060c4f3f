// Discrete distributions for importance sampling: a piecewise-constant one over [0,1) (pbrt-v4
// PiecewiseConstant1D) for choosing triangles by area, and an alias table for choosing a
// texel of an environment map. Zero weights get zero probability.
// Discrete sampling inverts the CDF with a guide table (Chen & Asau 1974, the "cutpoint
// method"): the bin of u·n gives a starting index, so a search takes O(1) steps on average.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "brdf/vec.h"

namespace facet::render {

class Distribution1D {
 public:
  Distribution1D() = default;
  /// Weights ≥ 0 (at least one > 0, else uniform).
  explicit Distribution1D(std::vector<double> weights);
  /// Discrete: index i with probability p_i, and u re-scaled into [0,1) within the bin.
  size_t sample_discrete(float u, float* prob = nullptr, float* u_remapped = nullptr) const;
  float probability(size_t i) const { return cdf_[i + 1] - cdf_[i]; }
  size_t size() const { return cdf_.size() - 1; }
  double total() const { return total_; }

 private:
  // Single-precision CDF (the probability of bin i is cdf_[i+1] − cdf_[i], exactly what
  // sampling uses; zero-weight bins have exactly zero width): small, so that a lat-long map's
  // tables stay in cache.
  std::vector<float> cdf_;
  std::vector<uint32_t> guide_;  ///< guide_[j]: the first bin i with cdf_[i + 1] > j / guide_.size()
  double total_ = 0;
};

/// Walker's alias method (Vose 1991, "A linear algorithm for generating random numbers with
/// a given distribution"): a discrete distribution sampled in O(1) with one table lookup and
/// one comparison, whatever its size — the lat-long environment's choice of texel.
class AliasTable {
 public:
  AliasTable() = default;
  /// Weights ≥ 0 (non-finite ones count as 0; all zero: uniform).
  explicit AliasTable(const std::vector<double>& weights);
  /// Index i with probability p_i from 64 uniform random bits (which pick a bin: a float's 24
  /// bits would favour some bins of a table whose size is not a power of two by up to
  /// size/2²⁴) and an independent uniform u_coin in [0, 1).
  uint32_t sample(uint64_t bits, float u_coin) const {
    uint32_t i = uint32_t((static_cast<unsigned __int128>(bits) * bins_.size()) >> 64);
    const Bin& b = bins_[i];
    return u_coin < b.keep ? i : b.alias;
  }
  float probability(size_t i) const { return prob_[i]; }
  size_t size() const { return bins_.size(); }

 private:
  struct Bin {
    float keep = 1;      ///< probability of keeping this bin's own index
    uint32_t alias = 0;  ///< the index taken otherwise
  };
  std::vector<Bin> bins_;
  std::vector<float> prob_;
};

}  // namespace facet::render
