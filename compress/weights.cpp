// Fit weights (see weights.h).
#include "compress/weights.h"

#include <algorithm>

namespace facet::compress {

double reference_value(const SampleSet& s, const float* values) {
  std::vector<float> p;
  p.reserve(s.size());
  double pos_sum = 0;
  size_t pos_n = 0;
  for (size_t j = 0; j < s.size(); ++j) {
    float v = values[j];
    if (std::isnan(v)) continue;
    float x = s.wvi[j] * v;
    p.push_back(x);
    if (x > 0) {
      pos_sum += x;
      ++pos_n;
    }
  }
  if (p.empty() || pos_n == 0) return 1.0;
  auto mid = p.begin() + p.size() / 2;
  std::nth_element(p.begin(), mid, p.end());
  double med = *mid;
  if (med > 0) return med;
  return pos_sum / double(pos_n);
}

double compute_weights(const SampleSet& s, const float* values, const WeightParams& wp,
                       std::vector<float>& w) {
  double rho_bar = reference_value(s, values);
  w.resize(s.size());
  for (size_t j = 0; j < s.size(); ++j) {
    float v = values[j];
    double wvi = s.wvi[j];
    if (wp.log_error) {
      const double c = double(s.wi[j].z) * s.wo[j].z, x = wp.log_floor + double(v) * c;  // wvi = wV·c
      w[j] = std::isnan(v) ? 0.f : float(wvi * c / (x * x));
      continue;
    }
    if (wp.importance_exponent != 1.0) {
      double wi = double(s.wi[j].z) * s.wo[j].z;  // wI; wvi = wV·wI
      wvi *= std::pow(wi, wp.importance_exponent - 1.0);
    }
    w[j] = std::isnan(v) ? 0.f : float(wvi * compressive_weight(double(v) / rho_bar, wp));
  }
  return rho_bar;
}

}  // namespace facet::compress
