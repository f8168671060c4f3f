// Resampling on the Rusinkiewicz grid (see resample.h).
#include "compress/resample.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "brdf/angles.h"
#include "brdf/util/error.h"
#include "brdf/util/progress.h"

namespace facet::compress {

MaskCounts& MaskCounts::operator+=(const MaskCounts& o) {
  below_horizon += o.below_horizon;
  grazing += o.grazing;
  no_data += o.no_data;
  nan += o.nan;
  inf += o.inf;
  negative += o.negative;
  huge += o.huge;
  return *this;
}

namespace {
// Node → directions, and classification: 0 kept, 1 below horizon, 2 grazing.
int node_dirs(const GridSpec& g, size_t flat, Vec3& wi, Vec3& wo, HalfDiff& a) {
  size_t kd = flat % g.phi_d.n;
  size_t r = flat / g.phi_d.n;
  size_t id = r % g.theta_d.n;
  r /= g.theta_d.n;
  size_t jh = r % g.phi_h.n;
  size_t ih = r / g.phi_h.n;
  a.theta_h = float(g.narrowing.empty() ? g.theta_h.node(int(ih))
                                        : unwarp_theta_h(g.theta_h.node(int(ih)), g.narrowing[id]));
  a.phi_h = float(g.phi_h.node(int(jh)));
  a.theta_d = float(g.theta_d.node(int(id)));
  a.phi_d = float(g.phi_d.node(int(kd)));
  half_diff_to_dirs(a, wi, wo);
  if (!(wi.z > 0) || !(wo.z > 0)) return 1;
  if (wi.z < kGrazingCos || wo.z < kGrazingCos) return 2;
  return 0;
}
}  // namespace

SampleSet make_sample_set(const GridSpec& grid) {
  validate_grid(grid, "fit grid");
  SampleSet s;
  s.grid = grid;
  size_t n = grid.size();
  if (n > (size_t(1) << 31)) fail("fit grid: ", n, " nodes is too many (at most 2^31)");
  s.grid_nodes = n;
  std::vector<uint8_t> cls(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    Vec3 wi, wo;
    HalfDiff a;
    for (size_t f = r.begin(); f != r.end(); ++f) cls[f] = uint8_t(node_dirs(grid, f, wi, wo, a));
  });
  std::vector<uint32_t> flat;
  flat.reserve(n / 2);
  size_t per_cell = size_t(grid.theta_d.n) * grid.phi_d.n;
  s.d_begin.assign(grid.d_size() + 1, 0);
  for (size_t f = 0; f < n; ++f) {
    if (cls[f] == 1) ++s.geometry.below_horizon;
    else if (cls[f] == 2) ++s.geometry.grazing;
    else {
      flat.push_back(uint32_t(f));
      ++s.d_begin[f / per_cell + 1];
    }
  }
  for (size_t c = 0; c < grid.d_size(); ++c) s.d_begin[c + 1] += s.d_begin[c];
  size_t m = flat.size();
  s.f_node.resize(m);
  s.gi0.resize(m);
  s.go0.resize(m);
  s.gti.resize(m);
  s.gto.resize(m);
  for (auto* v : {&s.gpi0, &s.gpo0, &s.gpi1, &s.gpo1}) v->resize(m);
  s.gpti.resize(m);
  s.gpto.resize(m);
  s.inv_cc.resize(m);
  s.wvi.resize(m);
  s.grazing80.resize(m);
  s.wi.resize(m);
  s.wo.resize(m);
  // Volume form with the cell widths of non-uniform axes: a uniform axis gives exactly
  // 4 sin θh sin θd cos θd (METHOD.md); a square-root θh axis multiplies it by the ratio of its
  // cell width to the uniform one, so E still approximates the integral over direction pairs.
  auto width_ratio = [](const Axis& a, int i) {
    return a.spacing == Spacing::Uniform ? 1.0 : a.cell_width(i) * a.n / (double(a.hi) - a.lo);
  };
  const float cos80 = std::cos(80.f * kPi / 180.f);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j != r.end(); ++j) {
      size_t f = flat[j];
      Vec3 wi, wo;
      HalfDiff a;
      node_dirs(grid, f, wi, wo, a);
      size_t id = (f / grid.phi_d.n) % grid.theta_d.n;
      size_t ih = f / (size_t(grid.phi_d.n) * grid.theta_d.n * grid.phi_h.n);
      s.f_node[j] = uint16_t(grid.f_phi.n > 1 ? id * grid.f_phi.n + f % grid.phi_d.n : id);
      Lerp li = grid.g.lerp(theta_of(wi)), lo = grid.g.lerp(theta_of(wo));
      // Store (i0, t) with i0 + 1 always a valid node: a clamp at the top end becomes
      // (n − 2, 1), at the bottom (0, 0).
      auto fix = [&](Lerp l) {
        if (l.i1 == l.i0) {
          if (l.i0 >= grid.g.n - 1) { l.i0 = grid.g.n - 2; l.t = 1.f; }
          else { l.i0 = 0; l.t = 0.f; }
        }
        return l;
      };
      li = fix(li);
      lo = fix(lo);
      s.gi0[j] = uint16_t(li.i0);
      s.gti[j] = li.t;
      s.go0[j] = uint16_t(lo.i0);
      s.gto[j] = lo.t;
      Lerp pi = grid.g_phi.lerp(std::atan2(wi.y, wi.x)), po = grid.g_phi.lerp(std::atan2(wo.y, wo.x));
      s.gpi0[j] = uint8_t(pi.i0);
      s.gpi1[j] = uint8_t(pi.i1);
      s.gpti[j] = pi.t;
      s.gpo0[j] = uint8_t(po.i0);
      s.gpo1[j] = uint8_t(po.i1);
      s.gpto[j] = po.t;
      s.inv_cc[j] = 1.f / (wi.z * wo.z);
      double wv = 4.0 * std::sin(double(a.theta_h)) * std::sin(double(a.theta_d)) *
                  std::cos(double(a.theta_d)) * width_ratio(grid.theta_h, int(ih)) *
                  width_ratio(grid.theta_d, int(id));
      if (!grid.narrowing.empty()) {
        // The cell of θh' around the node spans dθh/dθh' times as much θh (tan θh = W tan θh').
        const double w = grid.narrowing[id], t = grid.theta_h.node(int(ih));
        const double c = std::cos(t), sn = std::sin(t);
        wv *= w / (c * c + w * w * sn * sn);
      }
      s.wvi[j] = float(wv * wi.z * wo.z);
      s.grazing80[j] = (wi.z < cos80 || wo.z < cos80) ? 1 : 0;
      s.wi[j] = wi;
      s.wo[j] = wo;
    }
  });
  s.node = std::move(flat);
  return s;
}

Resampled resample(const Brdf& brdf, const GridSpec& grid, std::span<const float> wavelengths,
                   bool progress) {
  auto t0 = std::chrono::steady_clock::now();
  Resampled out;
  out.samples = make_sample_set(grid);
  bool native = wavelengths.empty();
  if (native) {
    auto b = brdf.bands();
    if (b.empty())
      fail("resample: '", brdf.describe(), "' has no native bands; give the wavelengths to fit at");
    out.wavelengths.assign(b.begin(), b.end());
    out.kind = brdf.band_kind();
  } else {
    out.wavelengths.assign(wavelengths.begin(), wavelengths.end());
    for (size_t i = 1; i < out.wavelengths.size(); ++i)
      if (!(out.wavelengths[i] > out.wavelengths[i - 1]))
        fail("resample: wavelengths must increase (", out.wavelengths[i - 1], ", ", out.wavelengths[i], ")");
    out.kind = BandKind::Spectral;
  }
  size_t nb = out.wavelengths.size(), m = out.samples.size();
  if (nb == 0) fail("resample: no bands to fit");
  out.values.assign(nb * m, 0.f);
  std::vector<std::atomic<uint64_t>> counts(nb * 4);
  std::atomic<uint64_t> no_data{0};
  Progress bar("Resampling", m, "samples", progress);
  const SampleSet& s = out.samples;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 256), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<float> v(nb);
    for (size_t j = r.begin(); j != r.end(); ++j) {
      if (!brdf.has_data(s.wi[j], s.wo[j])) {
        no_data.fetch_add(1, std::memory_order_relaxed);
        for (size_t b = 0; b < nb; ++b) out.values[b * m + j] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      if (native) brdf.eval_bands(s.wi[j], s.wo[j], v);
      else brdf.eval(s.wi[j], s.wo[j], out.wavelengths, v);
      for (size_t b = 0; b < nb; ++b) {
        float x = v[b];
        int why = std::isnan(x) ? 0 : std::isinf(x) ? 1 : x < 0 ? 2 : x > kHugeValue ? 3 : -1;
        if (why >= 0) {
          counts[b * 4 + why].fetch_add(1, std::memory_order_relaxed);
          x = std::numeric_limits<float>::quiet_NaN();
        }
        out.values[b * m + j] = x;
      }
    }
    bar.add(r.size());
  });
  bar.done();
  out.no_data = no_data;
  out.masked.resize(nb);
  for (size_t b = 0; b < nb; ++b) {
    out.masked[b].nan = counts[b * 4 + 0];
    out.masked[b].inf = counts[b * 4 + 1];
    out.masked[b].negative = counts[b * 4 + 2];
    out.masked[b].huge = counts[b * 4 + 3];
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace facet::compress
