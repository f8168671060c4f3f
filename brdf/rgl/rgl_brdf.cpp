// RGL measured BSDF: evaluation, sampling and pdf after powitacq, reductions after Mitsuba 3;
// loading and describing .bsdf files. See rgl_brdf.h.
#include "brdf/rgl/rgl_brdf.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "brdf/angles.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"

namespace facet {

namespace {

/// a with its sign flipped unless b is negative (Mitsuba's mulsign_neg).
inline float mulsign_neg(float a, float b) { return std::signbit(b) ? a : -a; }

/// Jacobian of the square → hemisphere map at u.x (θ = u²π/2, φ = (2v − 1)π), floored as in
/// powitacq, times the half-vector → reflected-direction factor 4 (wi·wm).
inline float warp_jacobian(float ux, float sin_theta_m, float wi_dot_wm) {
  return std::max(2.f * kPi * kPi * ux * sin_theta_m, 1e-6f) * 4.f * wi_dot_wm;
}

constexpr float kMinCosOut = 1e-6f;

/// No NaN or infinity in either direction (z > 0 is tested separately).
inline bool finite_dirs(const Vec3& a, const Vec3& b) {
  return std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z);
}  // floor of cos θo when dividing fr·cos θo by it

}  // namespace

RglBrdf::RglBrdf(RglTables t, std::string name)
    : name_(std::move(name)), description_(t.description), rgb_(t.rgb),
      isotropic_(t.isotropic()), reduction_(t.reduction()) {
  check_rgl_tables(t, name_);
  using K0 = Warp2D<0>::Kind;
  using K2 = Warp2D<2>::Kind;
  ndf_ = Warp2D<0>(t.ndf_w, t.ndf_h, std::move(t.ndf), {}, K0::Table);
  sigma_ = Warp2D<0>(t.sigma_w, t.sigma_h, std::move(t.sigma), {}, K0::Table);
  vndf_ = Warp2D<2>(t.vndf_w, t.vndf_h, std::move(t.vndf), {t.phi_i, t.theta_i}, K2::Distribution);
  luminance_ = Warp2D<2>(t.n, t.n, std::move(t.luminance), {t.phi_i, t.theta_i}, K2::Distribution);
  rank_ = t.basis_rank();
  if (rank_ > 0) {
    // A node's K coefficients side by side ([φi][θi][y][x][k]), so one lookup reads them all.
    // The basis band by band ([b][k]): a band's value reads K neighbouring floats.
    const size_t nb = t.n_bands();
    basis_.resize(t.basis.size());
    for (size_t k = 0; k < rank_; ++k)
      for (size_t b = 0; b < nb; ++b) basis_[b * rank_ + k] = t.basis[k * nb + b];
    const size_t slices = t.n_phi() * t.n_theta(), nn = size_t(t.n) * t.n;
    std::vector<float> c(t.values.size());
    for (size_t s = 0; s < slices; ++s)
      for (size_t k = 0; k < rank_; ++k)
        for (size_t j = 0; j < nn; ++j) c[(s * nn + j) * rank_ + k] = t.values[(s * rank_ + k) * nn + j];
    std::vector<float>().swap(t.values);
    coefficients_ = Warp2D<2>(t.n, t.n, uint32_t(rank_), std::move(c), {t.phi_i, t.theta_i});
  } else {
    std::vector<float> last = rgb_ ? std::vector<float>{0.f, 1.f, 2.f} : t.wavelengths;
    values_ = Warp2D<3>(t.n, t.n, std::move(t.values), {t.phi_i, t.theta_i, last}, Warp2D<3>::Kind::Table);
  }
  if (rgb_) bands_.assign(std::begin(kRgbNominal), std::end(kRgbNominal));
  else bands_ = t.wavelengths;
  if (rank_ > 0) band_index_ = IntervalIndex(bands_);
}

std::string RglBrdf::describe() const {
  std::string d = str("RGL ", rgb_ ? "RGB" : "spectral", " ",
                      isotropic_ ? "isotropic" : "anisotropic", ": ", name_);
  if (!isotropic_ && reduction_ != 1) d += str(" (phi_i reduction ", reduction_, ")");
  return d;
}

std::span<const float> RglBrdf::bands() const { return bands_; }

size_t RglBrdf::memory_bytes() const {
  return ndf_.memory_bytes() + sigma_.memory_bytes() + vndf_.memory_bytes() +
         luminance_.memory_bytes() + values_.memory_bytes() + coefficients_.memory_bytes() +
         basis_.size() * sizeof(float);
}

void RglBrdf::coefficients(Vec2 sample, const float* param, float* c) const {
  coefficients_.eval_channels(sample, param, {c, rank_});
}

float RglBrdf::band_value(const float* c, size_t b) const {
  const float* row = basis_.data() + b * rank_;
  float v = 0.f;
  for (size_t k = 0; k < rank_; ++k) v += row[k] * c[k];
  return std::max(v, 0.f);
}

void RglBrdf::mirror(Vec3& wi, Vec3* wo, float& sx, float& sy) const {
  sx = sy = -1.f;  // mulsign_neg with a negative sign leaves values as they are
  if (reduction_ < 2) return;
  sy = wi.y;
  sx = reduction_ == 4 ? wi.x : sy;
  wi.x = mulsign_neg(wi.x, sx);
  wi.y = mulsign_neg(wi.y, sy);
  if (wo) {
    wo->x = mulsign_neg(wo->x, sx);
    wo->y = mulsign_neg(wo->y, sy);
  }
}

bool RglBrdf::pair_of(Vec3 wi, Vec3 wo, Pair& p) const {
  if (!(wi.z > 0.f && wo.z > 0.f) || !finite_dirs(wi, wo)) return false;
  float sx, sy;
  mirror(wi, &wo, sx, sy);
  p.wi = wi;
  p.wm = normalize(wi + wo);
  float theta_i = theta_of(wi), phi_i = std::atan2(wi.y, wi.x);
  p.theta_m = theta_of(p.wm);
  float phi_m = std::atan2(p.wm.y, p.wm.x);
  p.u_wi = {rgl_theta_to_u(theta_i), rgl_phi_to_u(phi_i)};
  p.u_wm = {rgl_theta_to_u(p.theta_m), rgl_phi_to_u(isotropic_ ? phi_m - phi_i : phi_m)};
  p.u_wm.y -= std::floor(p.u_wm.y);
  p.param[0] = phi_i;
  p.param[1] = theta_i;
  return true;
}

bool RglBrdf::factor_of(Vec2 u_wi, Vec2 u_wm, float& factor) const {
  float sigma = sigma_.eval(u_wi, nullptr);
  if (!(sigma > 0.f)) return false;  // a zero projected area (powitacq: inf)
  factor = ndf_.eval(u_wm, nullptr) / (4.f * sigma);
  return true;
}

std::optional<float> RglBrdf::ndf(const Vec3& h) const {
  if (!(h.z > 0.f) || !std::isfinite(h.x + h.y + h.z)) return 0.f;
  // Isotropic files hold the φ-average in every row (φ relative to φi): any φ reads it.
  Vec2 u{rgl_theta_to_u(theta_of(h)), rgl_phi_to_u(isotropic_ ? 0.f : std::atan2(h.y, h.x))};
  u.y -= std::floor(u.y);
  return ndf_.eval(u, nullptr);
}

bool RglBrdf::lookup(Vec3 wi, Vec3 wo, Lookup& q) const {
  Pair p;
  if (!pair_of(wi, wo, p)) return false;
  q.param[0] = p.param[0];
  q.param[1] = p.param[1];
  q.sample = vndf_.invert(p.u_wm, p.param).first;
  return factor_of(p.u_wi, p.u_wm, q.factor);
}

float RglBrdf::pdf_of(const Pair& p, Vec2 sample, float vndf_pdf) const {
  float lum_pdf = luminance_.eval(sample, p.param);
  float sin_theta_m = std::sin(p.theta_m);  // powitacq: sqrt(1 − z²), imprecise near the pole
  float pdf = vndf_pdf * lum_pdf / warp_jacobian(p.u_wm.x, sin_theta_m, dot(p.wi, p.wm));
  return std::isfinite(pdf) && pdf > 0.f ? pdf : 0.f;
}

void RglBrdf::spectra(Vec2 sample, const float* param, float scale, std::span<const float> lambda,
                      std::span<float> out) const {
  if (rgb_) {
    float c[3];
    values_.eval_last_nodes(sample, param, c);
    for (float& v : c) v = std::max(0.f, v) * scale;
    for (size_t k = 0; k < lambda.size(); ++k) {
      float b[3];
      rgb_basis(lambda[k], b);
      out[k] = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    }
    return;
  }
  if (rank_ > 0) {
    // The bands around each λ, as the spectra's last parameter is interpolated (clamped at the
    // ends), each band's value from the coefficients.
    float c[kMaxBasisRank];
    coefficients(sample, param, c);
    const size_t nb = bands_.size();
    for (size_t k = 0; k < lambda.size(); ++k) {
      const float l = lambda[k];
      size_t i = band_index_.interval(l);
      if (nb < 2) {
        out[k] = band_value(c, 0) * scale;
        continue;
      }
      i = std::min(i, nb - 2);
      float t = (l - bands_[i]) / (bands_[i + 1] - bands_[i]);
      t = t > 0.f ? std::min(t, 1.f) : 0.f;
      const float v0 = t < 1.f ? band_value(c, i) : 0.f, v1 = t > 0.f ? band_value(c, i + 1) : 0.f;
      out[k] = (v0 * (1.f - t) + v1 * t) * scale;
    }
    return;
  }
  values_.eval_last(sample, param, lambda, out);
  for (size_t k = 0; k < lambda.size(); ++k) out[k] *= scale;
}

void RglBrdf::eval_cos_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  Lookup q;
  if (!lookup(wi, wo, q)) {
    std::fill(out.begin(), out.end(), 0.f);
    return;
  }
  if (rank_ > 0) {
    float c[kMaxBasisRank];
    coefficients(q.sample, q.param, c);
    for (size_t b = 0; b < out.size(); ++b) out[b] = band_value(c, b) * q.factor;
    return;
  }
  values_.eval_last_nodes(q.sample, q.param, out);
  for (float& v : out) v = (rgb_ ? std::max(0.f, v) : v) * q.factor;
}

void RglBrdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  eval_cos_bands(wi, wo, out);
  float inv_cos = 1.f / std::max(wo.z, kMinCosOut);
  for (float& v : out) v *= inv_cos;
}

void RglBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                   std::span<float> out) const {
  Lookup q;
  if (!lookup(wi, wo, q)) {
    std::fill(out.begin(), out.end(), 0.f);
    return;
  }
  spectra(q.sample, q.param, q.factor / std::max(wo.z, kMinCosOut), lambda, out);
}

float RglBrdf::eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                        std::span<float> f) const {
  Pair p;
  std::fill(f.begin(), f.end(), 0.f);
  if (!pair_of(wi, wo, p)) return 0.f;
  auto [s, vndf_pdf] = vndf_.invert(p.u_wm, p.param);
  float factor;
  if (factor_of(p.u_wi, p.u_wm, factor)) spectra(s, p.param, factor / std::max(wo.z, kMinCosOut), lambda, f);
  return pdf_of(p, s, vndf_pdf);
}

BrdfSample RglBrdf::sample(const Vec3& wi, Vec2 u) const { return sample_eval(wi, u, {}, {}); }

BrdfSample RglBrdf::sample_eval(const Vec3& wi_in, Vec2 u, std::span<const float> lambda,
                                std::span<float> f) const {
  if (!(wi_in.z > 0.f) || !finite_dirs(wi_in, wi_in)) return {};
  Vec3 wi = wi_in;
  float sx, sy;
  mirror(wi, nullptr, sx, sy);
  float theta_i = theta_of(wi), phi_i = std::atan2(wi.y, wi.x);
  float param[2] = {phi_i, theta_i};
  auto [s, lum_pdf] = luminance_.sample({u.y, u.x}, param);
  auto [u_wm, vndf_pdf] = vndf_.sample(s, param);
  float phi_m = rgl_u_to_phi(u_wm.y) + (isotropic_ ? phi_i : 0.f);
  float theta_m = rgl_u_to_theta(u_wm.x);
  float sin_theta_m = std::sin(theta_m);
  Vec3 wm{std::cos(phi_m) * sin_theta_m, std::sin(phi_m) * sin_theta_m, std::cos(theta_m)};
  float d = dot(wi, wm);
  Vec3 wo = 2.f * d * wm - wi;
  if (!(wo.z > 0.f)) return {};
  float pdf = vndf_pdf * lum_pdf / warp_jacobian(u_wm.x, sin_theta_m, d);
  if (!(pdf > 0.f) || !std::isfinite(pdf)) return {};
  if (!lambda.empty()) {
    // fr at wo from s, the table position the sample came from (eval() finds the same one,
    // to rounding, by inverting the vndf warp at wo's half vector).
    float factor;
    Vec2 u_wi{rgl_theta_to_u(theta_i), rgl_phi_to_u(phi_i)};
    if (factor_of(u_wi, u_wm, factor)) spectra(s, param, factor / std::max(wo.z, kMinCosOut), lambda, f);
    else std::fill(f.begin(), f.end(), 0.f);
  }
  wo.x = mulsign_neg(wo.x, sx);
  wo.y = mulsign_neg(wo.y, sy);
  return {wo, pdf};
}

float RglBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  Pair p;
  if (!pair_of(wi, wo, p)) return 0.f;
  auto [s, vndf_pdf] = vndf_.invert(p.u_wm, p.param);
  return pdf_of(p, s, vndf_pdf);
}

BrdfPtr load_rgl(const std::string& path, const LoadOptions& options) {
  TensorFile file(path);
  return std::make_shared<RglBrdf>(
      is_spectral_pack(file) ? read_spectral_pack(file, options, true) : read_rgl_tables(file, options), path);
}

std::string describe_rgl(const std::string& path) {
  TensorFile file(path);
  const bool pack = is_spectral_pack(file);
  RglTables t = pack ? read_spectral_pack(file, {}, true) : read_rgl_tables(file, {});
  constexpr double kDeg = 180.0 / kPiD;
  std::ostringstream os;
  auto list = [&](const std::vector<float>& v, double scale) {
    for (size_t i = 0; i < v.size(); ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.4g", i ? " " : "", v[i] * scale);
      os << buf;
    }
  };
  const size_t np = t.n_phi(), nt = t.n_theta();
  os << "RGL measured BSDF (Dupuy & Jakob 2018 tensor file): " << path << "\n";
  if (pack) os << "  stored as:   " << describe_spectral_pack(file) << " (decoded below)\n";
  os << "  kind:        " << (t.rgb ? "RGB" : "spectral") << ", "
     << (t.isotropic() ? "isotropic" : "anisotropic");
  if (!t.isotropic())
    os << " (reduction " << t.reduction() << ": phi_i covers 2pi/" << t.reduction() << ")";
  os << "\n  incidences:  " << np << " phi_i x " << nt << " theta_i = " << np * nt << "\n";
  os << "    phi_i (deg):   ";
  list(t.phi_i, kDeg);
  os << "\n    theta_i (deg): ";
  list(t.theta_i, kDeg);
  os << "\n  bands:       ";
  if (t.rgb) {
    os << "3 (linear RGB)";
  } else {
    os << t.wavelengths.size() << " wavelengths, " << t.wavelengths.front() << " - "
       << t.wavelengths.back() << " nm";
    if (t.wavelengths.size() > 1)
      os << " (mean step " << (t.wavelengths.back() - t.wavelengths.front()) /
                                  (t.wavelengths.size() - 1) << " nm)";
  }
  os << "\n  tables:      ndf " << t.ndf_h << "x" << t.ndf_w << ", sigma " << t.sigma_h << "x"
     << t.sigma_w << ", vndf " << np << "x" << nt << "x" << t.vndf_h << "x" << t.vndf_w
     << ", luminance " << np << "x" << nt << "x" << t.n << "x" << t.n << ", "
     << (t.rgb ? "rgb " : "spectra ") << np << "x" << nt << "x" << t.n_bands() << "x" << t.n
     << "x" << t.n << "\n";
  os << "  jacobian:    " << int(t.jacobian)
     << " (facet and powitacq always apply ndf/(4 sigma); Mitsuba 3 only if set)\n";
  char size[64];
  std::snprintf(size, sizeof size, "%.1f MB (%llu bytes)", file.file_size() / 1e6,
                static_cast<unsigned long long>(file.file_size()));
  os << "  file size:   " << size << ", " << file.fields().size() << " fields\n";
  std::string desc = t.description;
  for (char& c : desc)
    if (c == '\n') c = ' ';
  os << "  description: " << (desc.empty() ? "(none)" : desc) << "\n";
  return os.str();
}

}  // namespace facet
