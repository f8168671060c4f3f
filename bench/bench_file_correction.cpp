// Issue 20's lead for ≤ 2 % at ≥ 300× and for `default` ≤ 5 % at ≥ 1000×, measured: the
// factored fit of an RGL file seen through the file's own parameterisation. The file's
// values are its spectra at its incidences × warped outgoing nodes, interpolated bilinearly
// over (φi, θi) and the warped square (RglBrdf); the fit, evaluated at the directions of the
// file's nodes and read back the same way, inherits that interpolant between incidences, which
// no table over (θh, φh, θd, φd) holds (a residual table exact on its nodes left 5.6 %).
//
// Modes (MODE), each rendered in the scene with the measured material replaced:
//   band, lum   the fit × a correction C on an M × M grid per incidence, C = file / fit at the
//               grid's directions (per band, or one luminance ratio), interpolated as the file
//               interpolates, the fit evaluated at the true directions (M = 32, band: 6.1 %);
//   fit         the fit's values on the file's nodes, read as the file reads its own (6.9 %);
//   fitlum      the same times the file's CIE-ȳ luminance ratio to the fit at each node, its
//               log box-averaged onto an M × M grid per incidence and read back bilinearly;
//   fitbands    the same per band (box-averaged logs; 3.8 % at M = 8: needs least squares);
//   fitband     a check of this bench: the exact ratio per band, which gives the file again.
// Measured on the main job's Morpho file, default fit, 256 spp against a 1024-spp render of
// the file, the bunny's pixels, noise removed: fitlum M = 4: 3.2 % [2.9, 3.5], M = 8: 2.4 %
// [2.0, 2.8], M = 16: 2.2 % [1.7, 2.6], M = 32: 0.0 %, at 136 / 148 / 197 / 394 kB with the
// fit and ndf, σ in f16 (like for like, 84.6 MB of the fitted bands: 622× / 570× / 429× / 215×); with the
// tiny fit M = 8: 3.0 % at 107 kB; with fine no better than default.
//
// Usage: bench_file_correction FILE.bsdf FIT.fbrdf|FILE.bsdf SCENE.json OUT_STEM M MODE [SPP] [SEED]
// Prints the bytes such a model would store (the fit, ndf and σ in f16, the correction in f16).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "brdf/angles.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "renderer/render.h"
#include "renderer/scene/scene_loader.h"

using namespace facet;

namespace {

class Corrected final : public Brdf {
 public:
  Corrected(BrdfPtr fit, std::shared_ptr<RglBrdf> c, std::shared_ptr<RglBrdf> ones)
      : fit_(std::move(fit)), c_(std::move(c)), ones_(std::move(ones)) {}
  std::string describe() const override { return "fit x correction in the file's parameterisation"; }
  std::span<const float> bands() const override { return fit_->bands(); }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda, std::span<float> out) const override {
    fit_->eval(wi, wo, lambda, out);
    std::vector<float> c(lambda.size()), o(lambda.size());
    c_->eval(wi, wo, lambda, c);
    ones_->eval(wi, wo, lambda, o);
    for (size_t k = 0; k < lambda.size(); ++k) out[k] *= o[k] > 0.f ? c[k] / o[k] : 1.f;
  }
  BrdfSample sample(const Vec3& wi, Vec2 u) const override { return fit_->sample(wi, u); }
  float pdf(const Vec3& wi, const Vec3& wo) const override { return fit_->pdf(wi, wo); }

 private:
  BrdfPtr fit_;
  std::shared_ptr<RglBrdf> c_, ones_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: %s FILE.bsdf FIT.fbrdf SCENE.json OUT_STEM M band|lum [SPP] [SEED]\n", argv[0]);
    return 2;
  }
  try {
    const std::string file_path = argv[1], scene_path = argv[3], stem = argv[4], mode = argv[6];
    uint32_t M = uint32_t(std::stoi(argv[5]));
    BrdfPtr fit = compress::load_material_file(argv[2]);  // a fit, or (a check of this bench) the file itself
    const std::vector<float> wl(fit->bands().begin(), fit->bands().end());
    LoadOptions lo;
    lo.lambda_min = wl.front();
    lo.lambda_max = wl.back();
    TensorFile tf(file_path);
    const RglTables t = read_rgl_tables(tf, lo);
    RglBrdf file(t, file_path);
    const size_t nt = t.n_theta(), slices = t.n_phi() * nt, nb = wl.size();
    Warp2D<2> vndf(t.vndf_w, t.vndf_h, t.vndf, {t.phi_i, t.theta_i}, Warp2D<2>::Kind::Distribution);
    Warp2D<0> ndf_table(t.ndf_w, t.ndf_h, t.ndf, {}, Warp2D<0>::Kind::Table);
    Warp2D<0> sigma_table(t.sigma_w, t.sigma_h, t.sigma, {}, Warp2D<0>::Kind::Table);
    // fit: the fit's values on the file's nodes, read as the file reads its own; fitlum: the same
    // times the file's luminance ratio to the fit there, smoothed to an M x M grid (log, box
    // average) and read back bilinearly.
    // fitbands: the same per band (the bound of any spectral correction at that resolution).
    const bool through = mode == "fit" || mode == "fitlum" || mode == "fitband" || mode == "fitbands";
    const bool per_band = mode == "fitbands";
    const uint32_t M_corr = M;
    if (mode == "fitlum" || per_band) M = t.n;
    const size_t mm = size_t(M) * M;
    const size_t layers = per_band ? nb : 1;  // log-ratio tables per incidence
    std::vector<double> log_ratio(slices * layers * mm, 0.0), ybar(nb);
    for (size_t b = 0; b < nb; ++b) ybar[b] = cie_y_bar(wl[b]);
    RglTables c = t, ones = t;
    c.n = ones.n = M;
    c.wavelengths = ones.wavelengths = wl;
    c.file_band_count = ones.file_band_count = uint32_t(nb);
    c.first_band = ones.first_band = 0;
    c.values.assign(slices * nb * mm, through ? 0.f : 1.f);  // through: no reflection below the horizon
    ones.values.assign(slices * nb * mm, 1.f);
    c.luminance.assign(slices * mm, 1.f);
    ones.luminance.assign(slices * mm, 1.f);
    std::vector<float> f(nb), m(nb);
    for (size_t s = 0; s < slices; ++s) {
      const float param[2] = {t.phi_i[s / nt], t.theta_i[s % nt]};
      const float phi_rel = t.isotropic() ? param[0] : 0.f;
      const float sig = sigma_table.eval({rgl_theta_to_u(param[1]), rgl_phi_to_u(param[0])}, nullptr);
      Vec3 wi = spherical_direction(param[1], param[0]);
      wi.z = std::max(wi.z, 1e-4f);
      wi = normalize(wi);
      for (uint32_t y = 0; y < M; ++y)
        for (uint32_t x = 0; x < M; ++x) {
          const Vec2 u_h = vndf.sample({float(x) / float(M - 1), float(y) / float(M - 1)}, param).first;
          const Vec3 h = spherical_direction(rgl_u_to_theta(u_h.x), rgl_u_to_phi(u_h.y) + phi_rel);
          Vec3 wo = reflect(wi, h);
          if (!(wo.z > 0.f)) continue;
          wo.z = std::max(wo.z, 1e-4f);
          wo = normalize(wo);
          fit->eval(wi, wo, wl, m);
          if (through) {
            const float d = ndf_table.eval(u_h, nullptr);
            for (size_t b = 0; b < nb; ++b)
              c.values[(s * nb + b) * mm + size_t(y) * M + x] = d > 0.f ? m[b] * wo.z * 4.f * sig / d : 0.f;
            if (per_band) {
              file.eval(wi, wo, wl, f);
              for (size_t b = 0; b < nb; ++b)
                if (f[b] > 0.f && m[b] > 0.f)
                  log_ratio[(s * layers + b) * mm + size_t(y) * M + x] = std::clamp(std::log(double(f[b]) / m[b]), -4.6, 4.6);
            }
            if (mode == "fitlum") {
              file.eval(wi, wo, wl, f);
              double fl = 0, ml = 0;  // luminance (CIE ȳ) of both
              for (size_t b = 0; b < nb; ++b) fl += ybar[b] * f[b], ml += ybar[b] * m[b];
              if (fl > 0 && ml > 0) log_ratio[s * mm + size_t(y) * M + x] = std::clamp(std::log(fl / ml), -4.6, 4.6);
            }
            if (mode == "fitband") {  // a check: exact per band, the file again
              file.eval(wi, wo, wl, f);
              for (size_t b = 0; b < nb; ++b) {
                float& v = c.values[(s * nb + b) * mm + size_t(y) * M + x];
                v = m[b] > 0.f ? v * f[b] / m[b] : (d > 0.f ? f[b] * wo.z * 4.f * sig / d : 0.f);
              }
            }
            continue;
          }
          file.eval(wi, wo, wl, f);
          double fl = 0, ml = 0;
          for (size_t b = 0; b < nb; ++b) fl += f[b], ml += m[b];
          for (size_t b = 0; b < nb; ++b) {
            double r = mode == "lum" ? (fl + 1e-12) / (ml + 1e-12) : (f[b] + 1e-9 * fl / nb) / (m[b] + 1e-9 * fl / nb);
            if (!(fl > 0) || !(ml > 0)) r = 1;
            c.values[(s * nb + b) * mm + size_t(y) * M + x] = float(std::clamp(r, 0.01, 100.0));
          }
        }
    }
    if (mode == "fitlum" || per_band) {  // smooth the log ratio to M_corr x M_corr and apply it
      const uint32_t Q = M_corr;
      for (size_t sl = 0; sl < slices * layers; ++sl) {
        const size_t s = sl / layers, layer = sl % layers;
        std::vector<double> coarse(size_t(Q) * Q, 0.0), count(size_t(Q) * Q, 0.0);
        for (uint32_t y = 0; y < M; ++y)
          for (uint32_t x = 0; x < M; ++x) {
            const uint32_t X = uint32_t(std::lround(double(x) / (M - 1) * (Q - 1)));
            const uint32_t Y = uint32_t(std::lround(double(y) / (M - 1) * (Q - 1)));
            coarse[size_t(Y) * Q + X] += log_ratio[sl * mm + size_t(y) * M + x];
            count[size_t(Y) * Q + X] += 1;
          }
        for (size_t i = 0; i < coarse.size(); ++i) coarse[i] = count[i] > 0 ? coarse[i] / count[i] : 0.0;
        for (uint32_t y = 0; y < M; ++y)
          for (uint32_t x = 0; x < M; ++x) {
            const double fx = double(x) / (M - 1) * (Q - 1), fy = double(y) / (M - 1) * (Q - 1);
            const uint32_t x0 = std::min(uint32_t(fx), Q - 2), y0 = std::min(uint32_t(fy), Q - 2);
            const double tx = fx - x0, ty = fy - y0;
            auto at = [&](uint32_t X, uint32_t Y) { return coarse[size_t(Y) * Q + X]; };
            const double r = (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) +
                             ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
            for (size_t b = per_band ? layer : 0; b < (per_band ? layer + 1 : nb); ++b)
              c.values[(s * nb + b) * mm + size_t(y) * M + x] *= float(std::exp(r));
          }
      }
    }
    if (through)  // the sampler's luminance table, from the values as the acquisition makes it
      for (size_t s = 0; s < slices; ++s)
        for (size_t j = 0; j < mm; ++j) {
          double l = 0;
          for (size_t b = 0; b < nb; ++b) l += ybar[b] * c.values[(s * nb + b) * mm + j];
          c.luminance[s * mm + j] = float(std::max(l, 0.0));
        }
    auto corr = std::make_shared<RglBrdf>(c, "correction");
    auto one = std::make_shared<RglBrdf>(ones, "ones");
    BrdfPtr product = std::make_shared<Corrected>(fit, corr, one);
    if (through) product = corr;
    const double bytes = double(std::filesystem::file_size(argv[2])) + 2.0 * (t.ndf.size() + t.sigma.size()) +
                         (mode == "fitlum" || per_band ? 2.0 * double(slices * layers) * M_corr * M_corr
                                            : 2.0 * double(slices * mm) * (mode == "lum" ? 1.0 : mode == "fit" ? 0.0 : double(nb)));
    std::printf("correction %u x %u (%s) over %zu incidences: about %.1f kB with the fit and ndf, sigma in f16\n", M, M,
                mode.c_str(), slices, bytes / 1e3);

    render::SceneOptions so;
    so.mode = render::MaterialMode::Compressed;
    so.check_output = false;
    if (argc > 7) so.spp = std::stoi(argv[7]);
    so.seed = argc > 8 ? std::stoull(argv[8]) : 2;
    const render::Scene probe = render::load_scene(scene_path, [&] {
      render::SceneOptions r = so;
      r.mode = render::MaterialMode::Reference;
      return r;
    }());
    for (const std::string& p : probe.measured_files()) so.fitted[p] = product;
    render::Scene scene = render::load_scene(scene_path, so);
    render::RenderOptions ro;
    render::RenderResult r = render::render(scene, ro);
    render::write_render_outputs(r, scene, stem);
    std::printf("wrote %s.exr\n", stem.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_file_correction: %s\n", e.what());
    return 1;
  }
  return 0;
}
