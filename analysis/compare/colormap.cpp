// Viridis ramp and error → ramp mapping (see colormap.h).
//
// Source of the table: the viridis colour map by Nathaniel J. Smith, Stéfan van der Walt and
// Eric Firing, from the mpl-colormaps project (github.com/BIDS/colormap, colormaps.py), which is
// released under CC0 / public domain and shipped by matplotlib as "viridis". The knots below are
// its entries 0, 8, 16, ..., 248 and 255 (of 256); linear interpolation between them stays
// within 0.0066 (1.7 / 255) of the full table in every channel.
#include "analysis/compare/colormap.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet::analysis {

namespace {

struct Knot {
  int index;  // entry of the 256-entry table
  Rgb rgb;
};

constexpr Knot kViridis[] = {
    {0, {0.267004f, 0.004874f, 0.329415f}},   {8, {0.277018f, 0.050344f, 0.375715f}},
    {16, {0.282327f, 0.094955f, 0.417331f}},  {24, {0.282884f, 0.135920f, 0.453427f}},
    {32, {0.278826f, 0.175490f, 0.483397f}},  {40, {0.270595f, 0.214069f, 0.507052f}},
    {48, {0.258965f, 0.251537f, 0.524736f}},  {56, {0.244972f, 0.287675f, 0.537260f}},
    {64, {0.229739f, 0.322361f, 0.545706f}},  {72, {0.214298f, 0.355619f, 0.551184f}},
    {80, {0.199430f, 0.387607f, 0.554642f}},  {88, {0.185556f, 0.418570f, 0.556753f}},
    {96, {0.172719f, 0.448791f, 0.557885f}},  {104, {0.160665f, 0.478540f, 0.558115f}},
    {112, {0.149039f, 0.508051f, 0.557250f}}, {120, {0.137770f, 0.537492f, 0.554906f}},
    {128, {0.127568f, 0.566949f, 0.550556f}}, {136, {0.120565f, 0.596422f, 0.543611f}},
    {144, {0.120638f, 0.625828f, 0.533488f}}, {152, {0.132268f, 0.655014f, 0.519661f}},
    {160, {0.157851f, 0.683765f, 0.501686f}}, {168, {0.196571f, 0.711827f, 0.479221f}},
    {176, {0.246070f, 0.738910f, 0.452024f}}, {184, {0.304148f, 0.764704f, 0.419943f}},
    {192, {0.369214f, 0.788888f, 0.382914f}}, {200, {0.440137f, 0.811138f, 0.340967f}},
    {208, {0.515992f, 0.831158f, 0.294279f}}, {216, {0.595839f, 0.848717f, 0.243329f}},
    {224, {0.678489f, 0.863742f, 0.189503f}}, {232, {0.762373f, 0.876424f, 0.137064f}},
    {240, {0.845561f, 0.887322f, 0.099702f}}, {248, {0.926106f, 0.897330f, 0.104071f}},
    {255, {0.993248f, 0.906157f, 0.143936f}},
};
constexpr int kKnots = sizeof(kViridis) / sizeof(kViridis[0]);

}  // namespace

Rgb viridis(double t) {
  if (!(t > 0.0)) return kViridis[0].rgb;  // also NaN
  if (t >= 1.0) return kViridis[kKnots - 1].rgb;
  double x = t * 255.0;
  int k = 0;
  while (k + 2 < kKnots && kViridis[k + 1].index <= x) ++k;
  const Knot& a = kViridis[k];
  const Knot& b = kViridis[k + 1];
  float f = float((x - a.index) / (b.index - a.index));
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = a.rgb[c] + f * (b.rgb[c] - a.rgb[c]);
  return out;
}

const std::vector<std::pair<double, Rgb>>& viridis_knots() {
  static const std::vector<std::pair<double, Rgb>> knots = [] {
    std::vector<std::pair<double, Rgb>> v;
    for (const Knot& k : kViridis) v.emplace_back(k.index / 255.0, k.rgb);
    return v;
  }();
  return knots;
}

double HeatmapScale::to_unit(double e) const {
  if (!(e == e)) return 0.0;
  double t = log ? (e <= lo ? 0.0 : std::log(e / lo) / std::log(hi / lo)) : (e - lo) / (hi - lo);
  return std::clamp(t, 0.0, 1.0);
}

std::vector<double> HeatmapScale::ticks() const {
  std::vector<double> t;
  auto push_near_end = [&](double v) {  // the top, replacing a tick too close below it
    double gap = log ? std::log(v / t.back()) : v - t.back();
    double min_gap = log ? std::log(1.4) : 0.4 * (t.size() > 1 ? t[1] - t[0] : v);
    if (!t.empty() && gap < min_gap && t.size() > 1) t.pop_back();
    if (t.empty() || v > t.back()) t.push_back(v);
  };
  if (!(hi > lo)) return {lo};
  if (log) {
    t.push_back(lo);
    for (int k = int(std::floor(std::log10(lo))); k <= int(std::ceil(std::log10(hi))); ++k)
      for (double m : {1.0, 2.0, 5.0}) {
        double v = m * std::pow(10.0, k);
        if (v > lo * 1.4 && v < hi / 1.4) t.push_back(v);
      }
    push_near_end(hi);
    return t;
  }
  double step = nice_ceil((hi - lo) / 5.0);
  // A step of 1, 2, 2.5 or 5 × 10^k (1.5, 3, ... would give odd ticks).
  double p = std::pow(10.0, std::floor(std::log10(step)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= step * (1.0 - 1e-9)) {
      step = m * p;
      break;
    }
  for (int i = 0; lo + i * step < hi * (1.0 - 1e-9); ++i) t.push_back(lo + i * step);
  push_near_end(hi);
  return t;
}

double nice_ceil(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail("nice_ceil: expected a positive finite value, got ", v);
  double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= v * (1.0 - 1e-12)) return m * p;
  return 10.0 * p;
}

HeatmapScale linear_scale(double max_error) {
  if (!(max_error > 0.0) || !std::isfinite(max_error))
    fail("heatmap scale: the maximum error must be a positive number, got ", max_error);
  HeatmapScale s;
  s.log = false;
  s.lo = 0.0;
  s.hi = max_error;
  s.rule = str("linear, 0 to ", max_error * 100.0, " %");
  return s;
}

HeatmapScale log_scale(double max_error, double decades) {
  if (!(max_error > 0.0) || !std::isfinite(max_error))
    fail("heatmap scale: the maximum error must be a positive number, got ", max_error);
  if (!(decades > 0.0) || decades > 12.0)
    fail("heatmap scale: the number of decades must be in (0, 12], got ", decades);
  HeatmapScale s;
  s.log = true;
  s.hi = max_error;
  s.lo = max_error / std::pow(10.0, decades);
  s.rule = str("logarithmic, ", s.lo * 100.0, " to ", s.hi * 100.0, " %");
  return s;
}

HeatmapScale auto_scale(double p99, bool log, double decades) {
  double top = p99 > 0.0 && std::isfinite(p99) ? nice_ceil(p99) : 0.01;
  HeatmapScale s = log ? log_scale(top, decades) : linear_scale(top);
  s.rule += " (top: p99 rounded up)";
  return s;
}

}  // namespace facet::analysis
