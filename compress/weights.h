// Per-sample fit weights w = wV · wI · wC(ρ*) exactly as METHOD.md ("Error and weights"),
// after Bagher et al. 2016: volume form wV = 4 sin θh sin θd cos θd, BRDF importance
// wI = cos θi cos θo (both precomputed per node in SampleSet::wvi), and the compressive weight
// wC = (f(ρ*/ρ̄; α) / (ρ*/ρ̄))^p, f(x; α) = (1 − e^(−αx))/α, p = 1.4, α = ln 2, ρ̄ the median of
// wV·wI·ρ* over the band's valid samples.
// Ours to decide (documented): the median is taken over the valid (unmasked) samples only; if
// it is 0 (more than half the values are zero) ρ̄ falls back to the mean of the positive
// wV·wI·ρ*, and for a band with no positive value to 1 (then wC ≡ 1, the band is all zero).
// wC(0) = 1 (the limit of f(x)/x). Masked samples (NaN) get w = 0.
#pragma once

#include <cmath>
#include <vector>

#include "compress/resample.h"

namespace facet::compress {

struct WeightParams {
  double p = 1.4;
  double alpha = 0.69314718055994530942;  ///< ln 2
  /// wI is raised to this power (1: the paper's cos θi cos θo; < 1 gives grazing samples
  /// more say, an option against the paper's named weakness).
  double importance_exponent = 1.0;
  /// Ours, instead of wI·wC: the weight whose squared error is, to first order, the squared
  /// error of ln(1 + fr·c), c = cos θi cos θo — the cosine-weighted log error by which compact
  /// BRDF models are compared (REFERENCES.md §5): w = wV · c² / (1 + ρ*·c)². Absolute where
  /// fr·c ≪ 1, relative where it is large: a grazing specular peak (fr·c in the hundreds on
  /// glossy paints) counts by its relative error, where the paper's weights give it ~1e-10 of
  /// the body's say (wI → cos² and wC → (αx)^-p at once).
  bool log_error = false;
  /// ε of the log-error weight: w = wV·c² / (ε + ρ*·c)², the error of ln(ε + fr·c) (1: the
  /// metric's own ln(1 + fr·c); smaller: relative down to darker values).
  double log_floor = 1.0;
};

/// (f(x; α)/x)^p, with its limit 1 at x = 0.
inline double compressive_weight(double x, const WeightParams& wp) {
  if (!(x > 1e-12)) return 1.0;
  double f = -std::expm1(-wp.alpha * x) / wp.alpha;
  return std::pow(f / x, wp.p);
}

/// ρ̄ of a band (see the header comment for the fallbacks).
double reference_value(const SampleSet& s, const float* values);

/// w[j] for every sample of a band; returns ρ̄.
double compute_weights(const SampleSet& s, const float* values, const WeightParams& wp,
                       std::vector<float>& w);

}  // namespace facet::compress
