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
    : image_(std::move(image)), scale_(scale), rotate_(rotate_deg * kPi / 180.f), d65_(Spectrum::d65(1.f)) {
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
}

Vec2 LatLongEnvironment::to_uv(const Vec3& d) const {
  float theta = std::acos(std::clamp(d.y, -1.f, 1.f));
  float phi = std::atan2(-d.z, d.x) - rotate_;
  phi = std::fmod(phi, 2 * kPi);
  if (phi < 0) phi += 2 * kPi;
  return {phi / (2 * kPi), theta / kPi};
}

Vec3 LatLongEnvironment::from_uv(Vec2 uv) const {
  float phi = uv.x * 2 * kPi + rotate_, theta = uv.y * kPi;
  float st = std::sin(theta);
  return {st * std::cos(phi), std::cos(theta), -st * std::sin(phi)};
}

void LatLongEnvironment::eval(const Vec3& dir, const SampledSpectrum& lambda, SampledSpectrum& out) const {
  Vec2 uv = to_uv(dir);
  int x = std::clamp(int(uv.x * image_.width), 0, image_.width - 1);
  int y = std::clamp(int(uv.y * image_.height), 0, image_.height - 1);
  const float* p = image_.at(x, y);
  for (int k = 0; k < kWavelengths; ++k) {
    float b[3];
    rgb_basis(lambda[k], b);
    out[k] = scale_ * d65_(lambda[k]) * (p[0] * b[0] + p[1] * b[1] + p[2] * b[2]);
  }
}

EnvSample LatLongEnvironment::sample(Vec2 u) const {
  float pdf_uv;
  Vec2 uv = dist_.sample(u, &pdf_uv);
  float st = std::sin(uv.y * kPi);
  if (!(pdf_uv > 0) || !(st > 0)) return {};
  return {from_uv(uv), pdf_uv / (2 * kPi * kPi * st)};
}

float LatLongEnvironment::pdf(const Vec3& dir) const {
  Vec2 uv = to_uv(dir);
  float st = std::sin(uv.y * kPi);
  if (!(st > 0)) return 0.f;
  return dist_.pdf(uv) / (2 * kPi * kPi * st);
}

std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg) {
  Image img = read_image(path);
  return std::make_unique<LatLongEnvironment>(std::move(img), scale, rotate_deg, path);
}

}  // namespace facet::render
