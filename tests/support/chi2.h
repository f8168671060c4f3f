// Chi-square goodness-of-fit test of a direction sampler against its pdf, the way pbrt-v4
// (bsdfs_test.cpp) and Mitsuba 3 (chi2.py) test BSDF samplers: histogram many samples on a
// (cos θ, φ) grid over the whole sphere, integrate the pdf over each cell numerically, pool the
// cells whose expected count is below 5, and compare with a Šidák-corrected significance level.
#pragma once

#include <functional>
#include <string>

#include "brdf/brdf.h"

namespace facet::test {

struct Chi2Options {
  int samples = 1'000'000;
  int cos_bins = 20;           ///< bins in cos θ over [−1, 1]
  int phi_bins = 40;           ///< bins in φ over [0, 2π)
  int integration_res = 12;    ///< Simpson sub-intervals per cell and axis (even)
  double alpha = 0.01;         ///< overall significance level ...
  int num_tests = 1;           ///< ... shared by this many tests (Šidák correction)
  uint64_t seed = 1;
};

struct Chi2Result {
  bool passed = false;
  double statistic = 0, p_value = 0;
  int dof = 0;
  double pdf_integral = 0;     ///< ∫ pdf dω over the sphere (≈ fraction of valid samples)
  double valid_fraction = 0;   ///< fraction of samples with pdf > 0
  std::string message;         ///< why it failed, for the test log
};

/// sample(u) returns a direction and its pdf (pdf 0 = failed sample, not counted);
/// pdf(w) is the density the sampler claims.
Chi2Result chi2_test(const std::function<BrdfSample(Vec2)>& sample,
                     const std::function<float(const Vec3&)>& pdf, const Chi2Options& opt = {});

/// Convenience for a BRDF conditioned on wi.
Chi2Result chi2_test_brdf(const Brdf& brdf, const Vec3& wi, const Chi2Options& opt = {});

/// Regularised upper incomplete gamma Q(a, x) (chi-square survival: Q(dof/2, χ²/2)).
double gamma_q(double a, double x);

/// Monte-Carlo directional albedo ∫ fr(wi, wo) cos θo dωo at wavelength lambda, using the
/// BRDF's own sampler; also returns the standard error.
struct AlbedoEstimate {
  double mean = 0, std_error = 0;
};
AlbedoEstimate directional_albedo(const Brdf& brdf, const Vec3& wi, float lambda, int samples,
                                  uint64_t seed = 7);

}  // namespace facet::test
