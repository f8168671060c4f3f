// Environment lights (see environment.h).
#include "renderer/lights/environment.h"

#include <algorithm>
#include <cmath>

#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"
#include "brdf/util/fast_trig.h"

namespace facet::render {
namespace {


// atan2 and acos to ~1e-5 rad — enough to land within one texel of the right one, which
// LatLongEnvironment::texel_of then settles exactly against its edge tables. (libm's atan2f
// costs ~30 ns, a third of a ray cast on the default scene.)
// atan on [0, 1]: odd minimax polynomial, |error| < 1e-5 rad.
float atan01(float t) {
  float t2 = t * t;
  return t * (0.99997726f + t2 * (-0.33262347f + t2 * (0.19354346f + t2 * (-0.11643287f + t2 * (0.05265332f + t2 * -0.01172120f)))));
}
// The octant and sign fix-ups are arithmetic, not branches: for a random direction each is
// a coin flip that a branch would mispredict half of the time.
float fast_atan2(float y, float x) {
  float ax = std::abs(x), ay = std::abs(y);
  float hi = std::max(ax, ay), lo = std::min(ax, ay);
  float a = atan01(lo / std::max(hi, 1e-30f));
  float steep = float(ay > ax), left = float(x < 0);
  a += steep * (0.5f * kPi - 2 * a);  // ay > ax: π/2 − a
  a += left * (kPi - 2 * a);          // x < 0: π − a
  return std::copysign(a, y);
}
// acos after Abramowitz & Stegun 4.4.45 (|error| < 7e-5 rad), reflected for x < 0.
float fast_acos(float x) {
  float ax = std::min(1.f, std::abs(x));
  float r = std::sqrt(1.f - ax) * (1.5707288f + ax * (-0.2121144f + ax * (0.0742610f + ax * -0.0187293f)));
  return r + float(x < 0) * (kPi - 2 * r);
}

}  // namespace

void ConstantEnvironment::bind(const SampledSpectrum& lambda, EnvSpectra& s) const {
  for (int k = 0; k < kWavelengths; ++k) s.basis[0][k] = radiance_(lambda[k]);
}

EnvSample ConstantEnvironment::sample(const EnvRandom& u) const {
  return {sample_uniform_sphere(u.pos), kUniformSpherePdf};
}

float ConstantEnvironment::pdf(const Vec3&) const { return kUniformSpherePdf; }

LatLongEnvironment::LatLongEnvironment(const Image& image, float scale, float rotate_deg, const std::string& source)
    : width_(image.width), height_(image.height) {
  if (image.width < 1 || image.height < 1 || image.channels < 3)
    fail("environment map ", source, ": expected an RGB image, got ", image.width, "×", image.height, "×",
         image.channels);
  if (!(scale >= 0 && std::isfinite(scale))) fail("environment map ", source, ": scale must be ≥ 0");
  if (!std::isfinite(rotate_deg)) fail("environment map ", source, ": rotation must be finite");
  double rot = std::fmod(double(rotate_deg) * kPiD / 180.0, 2 * kPiD);
  if (rot < 0) rot += 2 * kPiD;
  rotate_ = float(rot);
  // Edge tables: rows at θ = π·y/H, columns at φ = 2π·x/W + rotation.
  row_cos_.resize(height_ + 1);
  for (int y = 0; y <= height_; ++y) row_cos_[y] = float(std::cos(kPiD * y / height_));
  row_cos_[0] = 1.f;
  row_cos_[height_] = -1.f;
  col_cos_.resize(width_ + 1);
  col_sin_.resize(width_ + 1);
  for (int x = 0; x <= width_; ++x) {
    double phi = 2 * kPiD * x / width_ + rot;
    col_cos_[x] = float(std::cos(phi));
    col_sin_[x] = float(std::sin(phi));
  }
  const size_t n = image.pixel_count();
  gray_ = true;
  for (size_t i = 0; i < n && gray_; ++i) {
    const float* p = &image.pixels[i * image.channels];
    gray_ = p[0] == p[1] && p[1] == p[2];
  }
  std::vector<double> weight(n), row_weight(height_);
  stride_ = gray_ ? 2 : 4;
  texels_.assign(stride_ * n, 0.f);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const float* p = image.at(x, y);
      for (int c = 0; c < 3; ++c)
        if (!(p[c] >= 0.f && std::isfinite(p[c])))
          fail("environment map ", source, ": pixel (", x, ", ", y, ") has a negative or non-finite value");
      size_t i = size_t(y) * width_ + x;
      for (int c = 0; c < (gray_ ? 1 : 3); ++c) texels_[stride_ * i + 1 + c] = scale * p[c];
      // The texels of a row share one solid angle: the row's weights are the luminances.
      weight[i] = double(luminance(p));
      row_weight[y] += weight[i];
    }
  }
  std::vector<double> row_omega(height_);
  for (int y = 0; y < height_; ++y) {
    row_omega[y] = (std::cos(kPiD * y / height_) - std::cos(kPiD * (y + 1) / height_)) * 2 * kPiD / width_;
    row_weight[y] *= row_omega[y];
  }
  rows_ = AliasTable(row_weight);
  columns_.resize(n);
  std::vector<float> col_prob(width_);
  for (int y = 0; y < height_; ++y) {
    size_t r = size_t(y) * width_;
    AliasTable::build(&weight[r], width_, &columns_[r], col_prob.data());
    for (int x = 0; x < width_; ++x)
      texels_[stride_ * (r + x)] = float(double(rows_.probability(y)) * col_prob[x] / row_omega[y]);
  }
}

void LatLongEnvironment::bind(const SampledSpectrum& lambda, EnvSpectra& s) const {
  for (int k = 0; k < kWavelengths; ++k) {
    float d = d65_(lambda[k]);
    if (gray_) {
      s.basis[0][k] = d;  // a gray texel's spectrum is value × D65 (rgb_basis sums to one)
    } else {
      float b[3];
      rgb_basis(lambda[k], b);
      for (int c = 0; c < 3; ++c) s.basis[c][k] = d * b[c];
    }
  }
}

void LatLongEnvironment::texel_radiance(uint32_t texel, const EnvSpectra& s, SampledSpectrum& out) const {
  if (gray_) {
    float v = texels_[2 * size_t(texel) + 1];
    for (int k = 0; k < kWavelengths; ++k) out[k] = v * s.basis[0][k];
    return;
  }
  const float* c = &texels_[4 * size_t(texel) + 1];
  for (int k = 0; k < kWavelengths; ++k) out[k] = c[0] * s.basis[0][k] + c[1] * s.basis[1][k] + c[2] * s.basis[2][k];
}

LatLongEnvironment::Choice LatLongEnvironment::choose_texel(const EnvRandom& u) const {
  uint32_t y = rows_.sample(u.row_bits, u.row_coin);
  return {AliasTable::sample(&columns_[size_t(y) * uint32_t(width_)], uint32_t(width_), u.col_bits, u.col_coin), y};
}

uint32_t LatLongEnvironment::texel_of(const Vec3& d) const {
  float z = std::clamp(d.y, -1.f, 1.f);
  int y = std::clamp(int(fast_acos(z) * (float(height_) / kPi)), 0, height_ - 1);
  // Row y holds row_cos_[y + 1] ≤ cos θ ≤ row_cos_[y].
  while (y > 0 && z > row_cos_[y]) --y;
  while (y < height_ - 1 && z < row_cos_[y + 1]) ++y;
  float phi = fast_atan2(-d.z, d.x) - rotate_;  // ∈ (−3π, π]
  phi += float(phi < 0) * (2 * kPi);
  phi += float(phi < 0) * (2 * kPi);
  int x = std::clamp(int(phi * (float(width_) / (2 * kPi))), 0, width_ - 1);
  if (width_ >= 4) {
    // Column x spans the edges x and x + 1; (d.x, −d.z) before edge x: its cross product
    // with the edge direction is negative. The estimate is off by at most one column.
    auto side = [&](int e) { return col_cos_[e] * -d.z - col_sin_[e] * d.x; };
    if (side(x) < 0) x = x > 0 ? x - 1 : width_ - 1;
    else if (side(x + 1) >= 0) x = x + 1 < width_ ? x + 1 : 0;
  }
  return uint32_t(y) * uint32_t(width_) + uint32_t(x);
}

Vec3 LatLongEnvironment::direction_in(Choice c, Vec2 u) const {
  uint32_t x = c.x, y = c.y;
  float z0 = row_cos_[y], z1 = row_cos_[y + 1];
  float z = std::clamp(z0 + (z1 - z0) * u.y, z1, z0);
  float st = std::sqrt(std::max(0.f, 1.f - z * z));
  // φ = (column edge) + δ with δ = u.x · 2π/W: the edge's cosine and sine from the tables
  // texel_of() tests against, δ's from the small-angle polynomial (|δ| ≤ π/4 for W ≥ 8).
  float delta = u.x * (2 * kPi / float(width_)), cd, sd;
  if (width_ >= 8) {
    sincos_quarter(delta, sd, cd);
  } else {
    sd = std::sin(delta);
    cd = std::cos(delta);
  }
  float cp = col_cos_[x] * cd - col_sin_[x] * sd, sp = col_sin_[x] * cd + col_cos_[x] * sd;
  return {st * cp, z, -st * sp};
}

void LatLongEnvironment::eval(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const {
  texel_radiance(texel_of(dir), s, out);
}

EnvSample LatLongEnvironment::sample_texel(const EnvRandom& u, uint32_t& texel) const {
  Choice c = choose_texel(u);
  texel = c.y * uint32_t(width_) + c.x;
  float pdf = texel_pdf(texel);
  if (!(pdf > 0) || !std::isfinite(pdf)) return {};
  return {direction_in(c, u.pos), pdf};
}

EnvSample LatLongEnvironment::sample(const EnvRandom& u) const {
  uint32_t texel;
  return sample_texel(u, texel);
}

EnvSample LatLongEnvironment::sample_eval(const EnvRandom& u, const EnvSpectra& s, SampledSpectrum& out) const {
  uint32_t texel;
  EnvSample r = sample_texel(u, texel);
  if (r.pdf > 0) texel_radiance(texel, s, out);
  return r;
}

float LatLongEnvironment::pdf(const Vec3& dir) const { return texel_pdf(texel_of(dir)); }

float LatLongEnvironment::eval_pdf(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const {
  uint32_t i = texel_of(dir);
  texel_radiance(i, s, out);
  return texel_pdf(i);
}

std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg) {
  Image img = read_image(path);
  return std::make_unique<LatLongEnvironment>(img, scale, rotate_deg, path);
}

}  // namespace facet::render
