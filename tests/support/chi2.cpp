// Chi-square sampler test and albedo estimator (see chi2.h). The incomplete gamma function
// follows the textbook series / Lentz continued-fraction split at x = a + 1.
#include "support/chi2.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

namespace facet::test {

namespace {

double gamma_p_series(double a, double x) {
  double sum = 1.0 / a, term = sum;
  for (int n = 1; n < 10000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double gamma_q_fraction(double a, double x) {
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  if (x < a + 1) return 1.0 - gamma_p_series(a, x);
  return gamma_q_fraction(a, x);
}

Chi2Result chi2_test(const std::function<BrdfSample(Vec2)>& sample,
                     const std::function<float(const Vec3&)>& pdf, const Chi2Options& opt) {
  const int nc = opt.cos_bins, np = opt.phi_bins, cells = nc * np;
  std::vector<double> observed(cells, 0.0), expected(cells, 0.0);
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  auto cell_of = [&](const Vec3& w) {
    float z = std::clamp(w.z, -1.f, 1.f);
    int ic = std::min(nc - 1, static_cast<int>((z + 1) * 0.5f * nc));
    float phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    int ip = std::min(np - 1, static_cast<int>(phi / (2 * kPi) * np));
    return ic * np + ip;
  };
  Chi2Result r;
  int valid = 0;
  for (int i = 0; i < opt.samples; ++i) {
    float u0 = std::min(uni(rng), 0x1.fffffep-1f), u1 = std::min(uni(rng), 0x1.fffffep-1f);
    BrdfSample s = sample({u0, u1});
    if (!(s.pdf > 0)) continue;
    if (!std::isfinite(s.wo.x + s.wo.y + s.wo.z) || std::abs(length(s.wo) - 1) > 1e-3f) {
      r.message = "sampler returned a non-unit or non-finite direction";
      return r;
    }
    ++valid;
    observed[cell_of(s.wo)] += 1;
  }
  r.valid_fraction = double(valid) / opt.samples;

  // Integrate the pdf over every cell with composite Simpson in (z, φ): dω = dz dφ.
  const int m = opt.integration_res + (opt.integration_res & 1);
  double total = 0;
  for (int ic = 0; ic < nc; ++ic)
    for (int ip = 0; ip < np; ++ip) {
      double dz = 2.0 / nc / m;
      double p0 = 2 * kPiD * ip / np, dp = 2 * kPiD / np / m;
      double sum = 0;
      for (int a = 0; a <= m; ++a) {
        double wa = (a == 0 || a == m) ? 1 : (a % 2 ? 4 : 2);
        // z from integers, so the cell edge at the horizon is exactly 0 (not ±1e-17)
        double z = -1 + 2.0 * (ic * m + a) / (double(nc) * m), st = std::sqrt(std::max(0.0, 1 - z * z));
        for (int b = 0; b <= m; ++b) {
          double wb = (b == 0 || b == m) ? 1 : (b % 2 ? 4 : 2);
          double phi = p0 + b * dp;
          Vec3 w{float(st * std::cos(phi)), float(st * std::sin(phi)), float(z)};
          double p = pdf(w);
          if (!std::isfinite(p) || p < 0) {
            r.message = "pdf returned a negative or non-finite value";
            return r;
          }
          sum += wa * wb * p;
        }
      }
      double integral = sum * dz * dp / 9.0;
      expected[ic * np + ip] = integral * opt.samples;
      total += integral;
    }
  r.pdf_integral = total;

  // Pool cells with small expected counts (sorted ascending) until the pool reaches 5.
  std::vector<int> order(cells);
  for (int i = 0; i < cells; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
  double pool_obs = 0, pool_exp = 0, chi2 = 0;
  int dof = 0;
  for (int idx : order) {
    if (expected[idx] <= 1e-9 * opt.samples && observed[idx] > opt.samples * 1e-5 + 10) {
      std::ostringstream os;
      os << "cell " << idx << " got " << observed[idx] << " samples where the pdf is ~0";
      r.message = os.str();
      return r;
    }
    if (expected[idx] < 5) {
      pool_obs += observed[idx];
      pool_exp += expected[idx];
    } else {
      double d = observed[idx] - expected[idx];
      chi2 += d * d / expected[idx];
      ++dof;
    }
  }
  if (pool_exp > 0) {
    double d = pool_obs - pool_exp;
    chi2 += d * d / std::max(pool_exp, 5.0);
    ++dof;
  }
  dof -= 1;
  r.statistic = chi2;
  r.dof = dof;
  if (dof < 1) {
    r.message = "too few populated cells for a chi-square test";
    return r;
  }
  r.p_value = gamma_q(0.5 * dof, 0.5 * chi2);
  double alpha = 1 - std::pow(1 - opt.alpha, 1.0 / opt.num_tests);
  r.passed = r.p_value > alpha;
  std::ostringstream os;
  os << "chi2=" << chi2 << " dof=" << dof << " p=" << r.p_value << " (alpha " << alpha
     << "), pdf integral " << total << ", valid fraction " << r.valid_fraction;
  r.message = os.str();
  return r;
}

Chi2Result chi2_test_brdf(const Brdf& brdf, const Vec3& wi, const Chi2Options& opt) {
  return chi2_test([&](Vec2 u) { return brdf.sample(wi, u); },
                   [&](const Vec3& wo) { return brdf.pdf(wi, wo); }, opt);
}

AlbedoEstimate directional_albedo(const Brdf& brdf, const Vec3& wi, float lambda, int samples,
                                  uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < samples; ++i) {
    BrdfSample s = brdf.sample(wi, {std::min(uni(rng), 0x1.fffffep-1f), std::min(uni(rng), 0x1.fffffep-1f)});
    double v = 0;
    if (s.pdf > 0 && s.wo.z > 0) v = eval_at(brdf, wi, s.wo, lambda) * s.wo.z / s.pdf;
    sum += v;
    sum2 += v * v;
  }
  AlbedoEstimate a;
  a.mean = sum / samples;
  a.std_error = std::sqrt(std::max(0.0, sum2 / samples - a.mean * a.mean) / samples);
  return a;
}

}  // namespace facet::test
