// Environment lights (see environment.h).
#include "renderer/lights/environment.h"

#include <algorithm>
#include <cmath>

#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"

namespace facet::render {

void ConstantEnvironment::eval(const Vec3&, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  for (int k = 0; k < kWavelengths; ++k) out[k] = radiance_(lambda[k]);
}

EnvSample ConstantEnvironment::sample(Vec2 u) const { return {sample_uniform_sphere(u), kUniformSpherePdf}; }

float ConstantEnvironment::pdf(const Vec3&) const { return kUniformSpherePdf; }

LatLongEnvironment::LatLongEnvironment(Image image, float scale, float rotate_deg, const std::string& source)
    : image_(std::move(image)), scale_(scale), rotate_(rotate_deg * kPi / 180.f) {
  Spectrum d65 = Spectrum::d65(1.f);
  basis_.resize(701);
  d65_.resize(701);
  for (int i = 0; i <= 700; ++i) {
    float b[3];
    rgb_basis(300.f + i, b);
    d65_[i] = d65(300.f + i);
    for (int c = 0; c < 3; ++c) basis_[i][c] = d65_[i] * b[c];
  }
  if (image_.width < 1 || image_.height < 1 || image_.channels < 3)
    fail("environment map ", source, ": expected an RGB image, got ", image_.width, "×", image_.height, "×",
         image_.channels);
  if (!(scale >= 0 && std::isfinite(scale))) fail("environment map ", source, ": scale must be ≥ 0");
  std::vector<double> w(image_.pixel_count());
  for (int y = 0; y < image_.height; ++y) {
    double sin_theta = std::sin(kPiD * (y + 0.5) / image_.height);
    for (int x = 0; x < image_.width; ++x) {
      const float* p = image_.at(x, y);
      for (int c = 0; c < 3; ++c)
        if (!(p[c] >= 0.f && std::isfinite(p[c])))
          fail("environment map ", source, ": pixel (", x, ", ", y, ") has a negative or non-finite value");
      w[size_t(y) * image_.width + x] = luminance(p) * sin_theta;
    }
  }
  dist_ = Distribution2D(w, image_.width, image_.height);
  // A gray map (the studio) needs one value per texel, and rgb_basis sums to one, so its
  // spectrum is value × D65: a third of the memory and no basis mixing.
  bool gray = true;
  for (size_t p = 0; p < image_.pixel_count() && gray; ++p) {
    const float* c = &image_.pixels[p * image_.channels];
    gray = c[0] == c[1] && c[1] == c[2];
  }
  if (gray) {
    gray_.resize(image_.pixel_count());
    for (size_t p = 0; p < gray_.size(); ++p) gray_[p] = image_.pixels[p * image_.channels];
  }
}

Vec2 LatLongEnvironment::to_uv(const Vec3& d) const {
  float theta = std::acos(std::clamp(d.y, -1.f, 1.f));
  float phi = std::atan2(-d.z, d.x) - rotate_;
  // fmod returns its argument exactly when |phi| < 2π (always so without a rotation): skip it.
  if (!(std::abs(phi) < 2 * kPi)) phi = std::fmod(phi, 2 * kPi);
  if (phi < 0) phi += 2 * kPi;
  return {phi / (2 * kPi), theta / kPi};
}

Vec3 LatLongEnvironment::from_uv(Vec2 uv) const {
  float phi = uv.x * 2 * kPi + rotate_, theta = uv.y * kPi;
  float st = std::sin(theta);
  return {st * std::cos(phi), std::cos(theta), -st * std::sin(phi)};
}

void LatLongEnvironment::texel_radiance(int x, int y, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  if (!gray_.empty()) {
    float v = scale_ * gray_[size_t(y) * image_.width + x];
    for (int k = 0; k < kWavelengths; ++k) {
      float l = std::clamp(lambda[k] - 300.f, 0.f, 699.999f);
      int i = int(l);
      float t = l - float(i);
      out[k] = v * ((1 - t) * d65_[i] + t * d65_[i + 1]);
    }
    return;
  }
  const float* p = image_.at(x, y);
  for (int k = 0; k < kWavelengths; ++k) {
    float l = std::clamp(lambda[k] - 300.f, 0.f, 699.999f);
    int i = int(l);
    float t = l - float(i);
    const auto &b0 = basis_[i], &b1 = basis_[i + 1];
    float v0 = p[0] * b0[0] + p[1] * b0[1] + p[2] * b0[2];
    float v1 = p[0] * b1[0] + p[1] * b1[1] + p[2] * b1[2];
    out[k] = scale_ * ((1 - t) * v0 + t * v1);
  }
}

void LatLongEnvironment::eval(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  Vec2 uv = to_uv(dir);
  int x = std::clamp(int(uv.x * image_.width), 0, image_.width - 1);
  int y = std::clamp(int(uv.y * image_.height), 0, image_.height - 1);
  texel_radiance(x, y, lambda, out);
}

EnvSample LatLongEnvironment::sample(Vec2 u) const {
  float pdf_uv;
  Vec2 uv = dist_.sample(u, &pdf_uv);
  float st = std::sin(uv.y * kPi);
  if (!(pdf_uv > 0) || !(st > 0)) return {};
  return {from_uv(uv), pdf_uv / (2 * kPi * kPi * st)};
}

EnvSample LatLongEnvironment::sample_eval(Vec2 u, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  float pdf_uv;
  Vec2 uv = dist_.sample(u, &pdf_uv);
  float theta = uv.y * kPi;
  float st = std::sin(theta);
  if (!(pdf_uv > 0) || !(st > 0)) return {};
  int x = std::clamp(int(uv.x * image_.width), 0, image_.width - 1);
  int y = std::clamp(int(uv.y * image_.height), 0, image_.height - 1);
  texel_radiance(x, y, lambda, out);
  // from_uv(uv), reusing sin θ (the same float expression, so the same bits).
  float phi = uv.x * 2 * kPi + rotate_;
  Vec3 dir{st * std::cos(phi), std::cos(theta), -st * std::sin(phi)};
  return {dir, pdf_uv / (2 * kPi * kPi * st)};
}

float LatLongEnvironment::pdf(const Vec3& dir) const {
  Vec2 uv = to_uv(dir);
  float st = std::sin(uv.y * kPi);
  if (!(st > 0)) return 0.f;
  return dist_.pdf(uv) / (2 * kPi * kPi * st);
}

float LatLongEnvironment::eval_pdf(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  Vec2 uv = to_uv(dir);
  int x = std::clamp(int(uv.x * image_.width), 0, image_.width - 1);
  int y = std::clamp(int(uv.y * image_.height), 0, image_.height - 1);
  texel_radiance(x, y, lambda, out);
  // sin θ from the direction itself (|d| = 1): no trigonometry.
  float st = std::sqrt(std::max(0.f, 1.f - dir.y * dir.y));
  if (!(st > 0)) return 0.f;
  return dist_.pdf(uv) / (2 * kPi * kPi * st);
}

std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg) {
  Image img = read_image(path);
  return std::make_unique<LatLongEnvironment>(std::move(img), scale, rotate_deg, path);
}

}  // namespace facet::render
