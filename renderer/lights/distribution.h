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
/// one comparison, whatever its size. The lat-long environment keeps one for its rows and one
/// per row for the columns (AliasTable::build into its own array).
class AliasTable {
 public:
  struct Bin {
    float keep = 1;      ///< probability of keeping this bin's own index
    uint32_t alias = 0;  ///< the index taken otherwise
  };
  AliasTable() = default;
  /// Weights ≥ 0 (non-finite ones count as 0; all zero: uniform).
  explicit AliasTable(const std::vector<double>& weights);
  /// Index i with probability p_i from 32 uniform random bits, which pick a bin (no bin of n
  /// is favoured by more than n/2³² relative), and an independent uniform u_coin in [0, 1).
  uint32_t sample(uint32_t bits, float u_coin) const { return sample(bins_.data(), uint32_t(bins_.size()), bits, u_coin); }
  static uint32_t sample(const Bin* bins, uint32_t n, uint32_t bits, float u_coin) {
    uint32_t i = uint32_t((uint64_t(bits) * n) >> 32);
    // A select, not a branch: the coin is a fair one for half-kept bins, which a branch
    // predictor gets wrong half of the time (it was a fifth of the environment sampler's cost).
    const Bin b = bins[i];
    const uint32_t keep = 0u - uint32_t(u_coin < b.keep);
    return (i & keep) | (b.alias & ~keep);
  }
  /// The table of n ≥ 1 weights into bins[0, n) and their probabilities into prob[0, n);
  /// returns the sum of the (sanitised) weights, 0 if all were zero (then uniform).
  static double build(const double* weights, size_t n, Bin* bins, float* prob);
  float probability(size_t i) const { return prob_[i]; }
  size_t size() const { return bins_.size(); }

 private:
  std::vector<Bin> bins_;
  std::vector<float> prob_;
};

}  // namespace facet::render
