// Virtual acquisition of RGL tables from a BRDF (Dupuy & Jakob 2018; Falcor's RGLAcquisition,
// extended to anisotropy). See acquisition.h for the steps.
#include "brdf/rgl/acquisition.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "brdf/angles.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "brdf/util/progress.h"

namespace facet {

namespace {

constexpr float kMeasureMinCos = 1e-4f;  // directions are lifted to at least this cos θ
constexpr float kRetroLambda = 532.f;    // Dupuy et al. 2015 measure retro-reflection at 532 nm
constexpr int kPowerIterations = 4;      // as the RGL paper and Falcor

Vec3 clamp_dir(Vec3 w) {
  w.z = std::max(w.z, kMeasureMinCos);
  return normalize(w);
}

/// Direction of a point of the RGL unit square (x → θ, y → φ), φ shifted by phi_offset.
Vec3 square_to_dir(Vec2 u, float phi_offset = 0.f) {
  return spherical_direction(rgl_u_to_theta(u.x), rgl_u_to_phi(u.y) + phi_offset);
}

/// Node (x, y) of a w × h grid spanning the unit square.
Vec2 node(uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
  return {float(x) / float(w - 1), float(y) / float(h - 1)};
}

/// Solid angle of the square → hemisphere map per unit area: 2π² u.x sin θ.
float square_jacobian(Vec2 u) { return 2.f * kPi * kPi * u.x * std::sin(rgl_u_to_theta(u.x)); }

/// NDF from retro-reflection by power iteration (Dupuy et al. 2015):
/// D(w_j) ∝ fr(w_j, w_j) cos θ_j · ∫ max(0, h·w_j) D(h) dh, the integral by the trapezoid rule
/// on the grid's nodes with their solid-angle weights. Returns [h][w] (unnormalised).
std::vector<float> power_iteration_ndf(const Brdf& model, uint32_t w, uint32_t h) {
  const size_t n = size_t(w) * h;
  std::vector<Vec3> dir(n);
  std::vector<float> retro(n), weight(n);
  tbb::parallel_for(size_t(0), n, [&](size_t j) {
    uint32_t x = uint32_t(j % w), y = uint32_t(j / w);
    Vec2 u = node(x, y, w, h);
    dir[j] = square_to_dir(u);
    Vec3 d = clamp_dir(dir[j]);
    retro[j] = std::max(0.f, eval_at(model, d, d, kRetroLambda) * d.z);
    float tx = (x == 0 || x == w - 1) ? 0.5f : 1.f, ty = (y == 0 || y == h - 1) ? 0.5f : 1.f;
    weight[j] = square_jacobian(u) * tx * ty / float((w - 1) * (h - 1));
  });
  std::vector<float> d(n, 1.f), next(n);
  for (int it = 0; it < kPowerIterations; ++it) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t j = r.begin(); j != r.end(); ++j) {
        double sum = 0;
        const Vec3 wj = dir[j];
        for (size_t k = 0; k < n; ++k) sum += std::max(0.f, dot(dir[k], wj)) * weight[k] * d[k];
        next[j] = float(retro[j] * sum);
      }
    });
    float peak = *std::max_element(next.begin(), next.end());
    if (!(peak > 0.f) || !std::isfinite(peak))
      fail("virtual acquisition: the model's retro-reflection is zero or not finite, so no "
           "NDF can be extracted from it");
    for (size_t j = 0; j < n; ++j) d[j] = next[j] / peak;
  }
  return d;
}

/// Midpoint quadrature of the tabulated NDF over the unit square: points h_k with weights
/// D(h_k)·dω_k, so that σ(w) = Σ max(0, h_k·w)·weight_k.
struct NdfQuadrature {
  std::vector<Vec3> h;
  std::vector<float> weight;
  NdfQuadrature(const Warp2D<0>& ndf, uint32_t mx, uint32_t my) {
    for (uint32_t j = 0; j < my; ++j)
      for (uint32_t i = 0; i < mx; ++i) {
        Vec2 u{(float(i) + 0.5f) / float(mx), (float(j) + 0.5f) / float(my)};
        float wgt = square_jacobian(u) / float(mx * my) * ndf.eval(u, nullptr);
        if (wgt > 0.f) {
          h.push_back(square_to_dir(u));
          weight.push_back(wgt);
        }
      }
  }
  float sigma(const Vec3& w) const {
    double s = 0;
    for (size_t k = 0; k < h.size(); ++k) s += std::max(0.f, dot(h[k], w)) * weight[k];
    return float(s);
  }
};

/// θi so that the φ-averaged σ(θ) is evenly spaced between θ = 0 and θ = π/2 (Falcor's rule;
/// σ made monotone by a running extremum). Falls back to evenly spaced u if σ is flat.
std::vector<float> choose_theta_i(const std::vector<float>& sigma, uint32_t w, uint32_t h,
                                  int count) {
  if (count == 1) return {0.f};
  uint32_t rows = h > 2 ? h - 1 : 1;  // the φ = π row repeats φ = −π
  std::vector<double> s(w, 0.0);
  for (uint32_t y = 0; y < rows; ++y)
    for (uint32_t x = 0; x < w; ++x) s[x] += sigma[size_t(y) * w + x] / rows;
  std::vector<double> m(w, 0.0);  // monotone distance from σ(0)
  for (uint32_t x = 1; x < w; ++x) m[x] = std::max(m[x - 1], std::abs(s[x] - s[0]));
  std::vector<float> theta(count);
  bool ok = m[w - 1] > 1e-6;
  for (int k = 0; ok && k < count; ++k) {
    double target = m[w - 1] * k / (count - 1);
    double u = 0;
    if (k == count - 1) {
      u = 1;
    } else if (k > 0) {
      uint32_t x = 1;
      while (x < w - 1 && m[x] < target) ++x;
      double a = m[x - 1], b = m[x];
      double t = b > a ? (target - a) / (b - a) : 0.0;
      u = (x - 1 + std::clamp(t, 0.0, 1.0)) / (w - 1);
    }
    theta[k] = std::min(rgl_u_to_theta(float(u)), 0.5f * kPi);
    if (k > 0 && !(theta[k] > theta[k - 1])) ok = false;
  }
  if (!ok)
    for (int k = 0; k < count; ++k)
      theta[k] = std::min(rgl_u_to_theta(float(k) / float(count - 1)), 0.5f * kPi);
  return theta;
}

/// A reduction of 2 stores φi over π only and the reader rotates the rest by π about the
/// normal; 4 stores π/2 and mirrors x and y. Refuse a model that lacks the symmetry (a sheared
/// finish, tilted_conductor) rather than write a file that is wrong over half its incidences:
/// fr at 64 fixed random pairs (with their mirror directions, where lobes peak) against the
/// transformed pairs, to 1e-3 relative (float rounding of symmetric models is ~1e-6).
void check_reduction_symmetry(const Brdf& model, const AcquisitionSettings& s) {
  std::vector<float> lambda;
  if (s.rgb || s.wavelengths.empty()) lambda = {kRgbNominal[0], kRgbNominal[1], kRgbNominal[2]};
  else lambda = {s.wavelengths.front(), s.wavelengths[s.wavelengths.size() / 2], s.wavelengths.back()};
  std::vector<float> a(lambda.size()), b(lambda.size());
  std::mt19937 rng(20240601u);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  // (sx, sy): x → sx·x, y → sy·y applied to both directions
  std::vector<std::pair<float, float>> maps = {{-1.f, -1.f}};
  if (s.reduction == 4) maps.insert(maps.end(), {{-1.f, 1.f}, {1.f, -1.f}});
  for (int i = 0; i < 64; ++i) {
    Vec3 wi = spherical_direction(std::acos(0.15f + 0.85f * u(rng)), 2 * kPi * u(rng));
    Vec3 wr = spherical_direction(std::acos(0.15f + 0.85f * u(rng)), 2 * kPi * u(rng));
    Vec3 wm{-wi.x, -wi.y, wi.z};
    for (const Vec3& wo : {wr, wm, normalize(wm + 0.1f * wr)}) {
      if (!(wo.z > 0.f)) continue;
      model.eval(wi, wo, lambda, a);
      for (auto [sx, sy] : maps) {
        model.eval({sx * wi.x, sy * wi.y, wi.z}, {sx * wo.x, sy * wo.y, wo.z}, lambda, b);
        for (size_t k = 0; k < lambda.size(); ++k)
          if (std::abs(a[k] - b[k]) > 1e-3f * std::max(a[k], b[k]) + 1e-30f)
            fail("virtual acquisition: reduction ", s.reduction, " assumes the material looks the same ",
                 s.reduction == 2 ? "rotated by pi about the normal" : "mirrored in x and in y", ", but ",
                 model.describe(), " does not (fr ", a[k], " vs ", b[k], " at ", lambda[k],
                 " nm): measure it with reduction 1 (phi_i over 2pi)");
      }
    }
  }
}

}  // namespace

float cie_y_bar(float lambda) {
  // Two asymmetric Gaussian lobes (Wyman, Sloan & Shirley 2013, eq. 2 and table 1).
  auto lobe = [](float x, float mu, float inv_left, float inv_right) {
    float t = (x - mu) * (x < mu ? inv_left : inv_right);
    return std::exp(-0.5f * t * t);
  };
  return 0.821f * lobe(lambda, 568.8f, 0.0213f, 0.0247f) +
         0.286f * lobe(lambda, 530.9f, 0.0613f, 0.0322f);
}

AcquisitionSettings acquisition_preset(const std::string& name, bool rgb, bool isotropic) {
  AcquisitionSettings s;
  s.rgb = rgb;
  s.isotropic = isotropic;
  int bands = 0;
  float lo = 0, hi = 0;
  if (name == "database") {
    s.n_phi_i = isotropic ? 1 : 16;
    s.n_theta_i = 8;
    s.ndf_theta = 128;
    s.ndf_phi = isotropic ? 2 : 128;
    s.vndf_res = 128;
    s.data_res = 32;
    bands = 195, lo = 360.f, hi = 1000.f;
  } else if (name == "small") {
    s.n_phi_i = isotropic ? 1 : 8;
    s.n_theta_i = 6;
    s.ndf_theta = 32;
    s.ndf_phi = isotropic ? 2 : 32;
    s.vndf_res = 32;
    s.data_res = 16;
    bands = 8, lo = 400.f, hi = 700.f;
  } else {
    fail("unknown acquisition preset '", name, "' (expected 'database' or 'small')");
  }
  if (!rgb)
    for (int i = 0; i < bands; ++i) s.wavelengths.push_back(lo + (hi - lo) * i / (bands - 1));
  return s;
}

std::vector<double> luminance_weights(const std::vector<float>& wl) {
  const size_t nb = wl.size();
  std::vector<double> y(nb, 0.0);
  double total = 0;
  for (size_t k = 0; k < nb; ++k) {
    const double lo = k > 0 ? 0.5 * (wl[k] - wl[k - 1]) : 0.0;
    const double hi = k + 1 < nb ? 0.5 * (wl[k + 1] - wl[k]) : 0.0;
    y[k] = cie_y_bar(wl[k]) * (nb > 1 ? lo + hi : 1.0);
    total += y[k];
  }
  for (double& v : y) v = total > 1e-9 ? v / total : 1.0 / double(nb);  // no visible band: uniform
  return y;
}

ProjectedArea projected_area(const std::vector<float>& ndf, uint32_t nw, uint32_t nh, bool isotropic) {
  Warp2D<0> ndf_table(nw, nh, ndf, {}, Warp2D<0>::Kind::Table);
  NdfQuadrature quad(ndf_table, std::min(2 * (nw - 1), 512u), isotropic ? 128u : std::min(2 * (nh - 1), 256u));
  ProjectedArea a;
  a.norm = quad.sigma({0, 0, 1});
  if (!(a.norm > 0.f) || !std::isfinite(a.norm)) fail("the NDF table integrates to zero (or is not finite)");
  a.sigma.assign(ndf.size(), 0.f);
  const uint32_t rows = isotropic ? 1 : nh;
  tbb::parallel_for(size_t(0), size_t(nw) * rows, [&](size_t j) {
    Vec2 u = node(uint32_t(j % nw), uint32_t(j / nw), nw, nh);
    if (isotropic) u.y = 0.5f;  // φ = 0; σ does not depend on φ
    a.sigma[j] = quad.sigma(square_to_dir(u)) / a.norm;
  });
  if (isotropic)
    for (uint32_t y = 1; y < nh; ++y) std::copy(a.sigma.begin(), a.sigma.begin() + nw, a.sigma.begin() + size_t(y) * nw);
  return a;
}

std::vector<float> vndf_tables(const RglTables& t, uint32_t nv) {
  Warp2D<0> ndf_table(t.ndf_w, t.ndf_h, t.ndf, {}, Warp2D<0>::Kind::Table);
  Warp2D<0> sigma_table(t.sigma_w, t.sigma_h, t.sigma, {}, Warp2D<0>::Kind::Table);
  const size_t nt = t.n_theta(), slices = t.n_phi() * nt;
  const bool isotropic = t.isotropic();
  std::vector<float> vndf(slices * nv * nv);
  tbb::parallel_for(size_t(0), slices, [&](size_t slice) {
    const float phi = t.phi_i[slice / nt], theta = t.theta_i[slice % nt];
    const Vec2 u_wi{rgl_theta_to_u(theta), rgl_phi_to_u(phi)};
    const Vec3 wi = clamp_dir(spherical_direction(theta, phi));
    const float phi_rel = isotropic ? phi : 0.f;
    const float sig = sigma_table.eval(u_wi, nullptr);
    float* out = vndf.data() + slice * nv * nv;
    for (uint32_t y = 0; y < nv; ++y)
      for (uint32_t x = 0; x < nv; ++x) {
        Vec2 u = node(x, y, nv, nv);
        Vec3 h = square_to_dir(u, phi_rel);
        float v = square_jacobian(u) * std::max(0.f, dot(wi, h)) * ndf_table.eval(u, nullptr);
        out[size_t(y) * nv + x] = sig > 0.f ? v / sig : 0.f;
      }
  });
  return vndf;
}

void acquire_values(const Brdf& model, RglTables& t, uint32_t n, bool progress_on) {
  const size_t nt = t.n_theta(), slices = t.n_phi() * nt;
  const bool isotropic = t.isotropic();
  Warp2D<0> ndf_table(t.ndf_w, t.ndf_h, t.ndf, {}, Warp2D<0>::Kind::Table);
  Warp2D<0> sigma_table(t.sigma_w, t.sigma_h, t.sigma, {}, Warp2D<0>::Kind::Table);
  Warp2D<2> vndf(t.vndf_w, t.vndf_h, t.vndf, {t.phi_i, t.theta_i}, Warp2D<2>::Kind::Distribution);
  Progress progress("Measuring", slices, "incidences", progress_on);
  auto incidence = [&](size_t slice, Vec3& wi, Vec2& u_wi) {
    float phi = t.phi_i[slice / nt], theta = t.theta_i[slice % nt];
    u_wi = {rgl_theta_to_u(theta), rgl_phi_to_u(phi)};
    wi = clamp_dir(spherical_direction(theta, phi));
  };
  const size_t nb = t.n_bands(), nn = size_t(n) * n;
  t.n = n;
  t.values.assign(slices * nb * nn, 0.f);
  t.luminance.assign(slices * nn, 0.f);
  std::vector<uint8_t> measured(t.rgb ? slices * nn : 0, 0);
  const bool model_rgb = model.band_kind() == BandKind::Rgb;
  const std::vector<float> rgb_lambda = rgb_node_wavelengths();  // rgb_from_spectrum's nodes
  const std::vector<double> ybar = t.rgb ? std::vector<double>(nb, 0.0) : luminance_weights(t.wavelengths);
  tbb::parallel_for(size_t(0), slices, [&](size_t slice) {
    Vec3 wi;
    Vec2 u_wi;
    incidence(slice, wi, u_wi);
    float param[2] = {t.phi_i[slice / nt], t.theta_i[slice % nt]};
    float phi_rel = isotropic ? param[0] : 0.f;
    float sig = sigma_table.eval(u_wi, nullptr);
    std::vector<float> f(t.rgb && !model_rgb ? rgb_lambda.size() : (t.rgb ? 3 : nb));
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        Vec2 u_h = vndf.sample(node(x, y, n, n), param).first;
        Vec3 h = square_to_dir(u_h, phi_rel);
        Vec3 wo = reflect(wi, h);
        float d = ndf_table.eval(u_h, nullptr);
        if (!(wo.z > 0.f) || !(d > 0.f)) continue;  // below the horizon: no reflection
        Vec3 woc = clamp_dir(wo);
        float scale = woc.z * 4.f * sig / d;
        size_t node_index = slice * nn + size_t(y) * n + x;
        float* out = t.values.data() + slice * nb * nn + size_t(y) * n + x;
        float lum = 0;
        if (!t.rgb) {
          model.eval(wi, woc, t.wavelengths, f);
          double acc = 0;
          for (size_t k = 0; k < nb; ++k) {
            out[k * nn] = f[k] * scale;
            acc += ybar[k] * out[k * nn];
          }
          lum = float(acc);
        } else {
          float c[3];
          if (model_rgb) {
            model.eval_bands(wi, woc, f);
            for (int k = 0; k < 3; ++k) c[k] = f[k];
          } else {
            model.eval(wi, woc, rgb_lambda, f);
            rgb_from_spectrum(f, c);  // its colour under D65 (spectrum.h)
          }
          for (int k = 0; k < 3; ++k) out[k * nn] = c[k] * scale;
          lum = 0.2126f * out[0] + 0.7152f * out[nn] + 0.0722f * out[2 * nn];
          measured[node_index] = 1;
        }
        t.luminance[node_index] = std::isfinite(lum) ? std::max(0.f, lum) : 0.f;
      }
    progress.add();
  });
  progress.done();
  if (t.rgb) {  // bit-packed mask of measured nodes, in table order, least significant bit first
    t.valid.assign((measured.size() + 7) / 8, 0);
    for (size_t i = 0; i < measured.size(); ++i)
      if (measured[i]) t.valid[i / 8] |= uint8_t(1u << (i % 8));
  }
  for (size_t i = 0; i < t.values.size(); ++i)
    if (!std::isfinite(t.values[i]))
      fail("virtual acquisition: the model returned a non-finite value (", t.values[i], ")");
}

RglTables acquire_rgl(const Brdf& model, const AcquisitionSettings& s) {
  if (s.n_theta_i < 1 || s.n_phi_i < 1 || s.ndf_theta < 2 || s.vndf_res < 2 || s.data_res < 2)
    fail("virtual acquisition: grid sizes must be >= 1 incidence and >= 2 table nodes");
  if (!s.isotropic && (s.n_phi_i < 3 ||
                       (s.reduction != 1 && s.reduction != 2 && s.reduction != 4)))
    fail("virtual acquisition: anisotropic files need >= 3 phi_i values and a reduction of "
         "1, 2 or 4 (got ", s.n_phi_i, " and ", s.reduction, ")");
  if (!s.rgb && s.wavelengths.empty()) fail("virtual acquisition: no wavelengths given");
  if (!s.isotropic && s.reduction != 1) check_reduction_symmetry(model, s);
  RglTables t;
  t.rgb = s.rgb;
  t.description = s.description;
  t.jacobian = 1;
  t.wavelengths = s.rgb ? std::vector<float>{} : s.wavelengths;
  t.file_band_count = uint32_t(t.n_bands());

  // 1. NDF on the (φ, θ) unit square.
  const uint32_t nw = uint32_t(s.ndf_theta), nh = s.isotropic ? 2u : uint32_t(std::max(2, s.ndf_phi));
  std::vector<float> ndf(size_t(nw) * nh);
  if (model.ndf(Vec3{0, 0, 1})) {
    const int avg = s.isotropic ? 64 : 1;  // isotropic files: the φ-average of D
    // At the horizon node cos(π/2) rounds to −4e-8, where a model's D is 0: tabulated so, the
    // data's division by D made the θi = 90° slice's edge nodes ~250x their neighbours (float
    // noise, different in mirrored rows). Clamped like every measured direction instead.
    tbb::parallel_for(size_t(0), ndf.size(), [&](size_t j) {
      Vec2 u = node(uint32_t(j % nw), uint32_t(j / nw), nw, nh);
      double sum = 0;
      for (int k = 0; k < avg; ++k) {
        float phi = s.isotropic ? 2.f * kPi * (k + 0.5f) / avg : rgl_u_to_phi(u.y);
        sum += model.ndf(clamp_dir(spherical_direction(rgl_u_to_theta(u.x), phi))).value_or(0.f);
      }
      ndf[j] = std::max(0.f, float(sum / avg));
    });
  } else {
    uint32_t ph = s.isotropic ? 32u : nh;
    std::vector<float> d = power_iteration_ndf(model, nw, ph);
    if (s.isotropic) {
      for (uint32_t x = 0; x < nw; ++x) {
        double sum = 0;
        for (uint32_t y = 0; y + 1 < ph; ++y) sum += d[size_t(y) * nw + x];
        ndf[x] = ndf[nw + x] = float(sum / (ph - 1));
      }
    } else {
      ndf = std::move(d);
    }
  }
  for (float v : ndf)
    if (!std::isfinite(v)) fail("virtual acquisition: the model's NDF is not finite");

  // 2. σ on the same grid, and the normalisation ∫ D cos θ = σ(ẑ) = 1.
  ProjectedArea area = projected_area(ndf, nw, nh, s.isotropic);
  for (float& v : ndf) v /= area.norm;
  t.ndf = std::move(ndf);
  t.sigma = std::move(area.sigma);
  t.ndf_w = t.sigma_w = nw;
  t.ndf_h = t.sigma_h = nh;

  // 3. The incidence grid.
  t.theta_i = choose_theta_i(t.sigma, nw, nh, s.n_theta_i);
  if (s.isotropic) {
    t.phi_i = {0.f};
  } else {
    float span = 2.f * kPi / float(s.reduction);
    for (int a = 0; a < s.n_phi_i; ++a) t.phi_i.push_back(-kPi + span * a / (s.n_phi_i - 1));
  }

  // 4. VNDF per incidence.
  const uint32_t nv = uint32_t(s.vndf_res);
  t.vndf_w = t.vndf_h = nv;
  t.vndf = vndf_tables(t, nv);

  // 5. Spectra (or RGB) at the warped data nodes, and their luminance.
  acquire_values(model, t, uint32_t(s.data_res), s.progress);
  check_rgl_tables(t, "virtual acquisition");
  return t;
}


}  // namespace facet
