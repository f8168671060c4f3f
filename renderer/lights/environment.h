// Environment lights: radiance arriving from infinitely far away along a direction. Constant
// (a spectrum, sampled uniformly over the sphere), and a lat-long RGB map — read from an image
// file through read_image, or the procedural studio (studio.h) — importance-sampled by
// luminance × solid angle. Map texels are RGB turned into spectra by facet's one RGB upsampling
// (rgb_basis of brdf/spectrum.h, which keeps gray exactly flat) times D65 normalised to Y = 1,
// so a white texel of value v is D65 of luminance v and a texel of colour c renders as c.
// Directions: world space, y up. A map's column is φ = atan2(−z, x) ∈ [0, 2π) (plus the
// rotation about y), its row θ = acos(y) from the top.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>
#include <string>

#include "brdf/vec.h"
#include "renderer/image/image.h"
#include "renderer/lights/distribution.h"
#include "renderer/spectrum/spectrum_curve.h"
#include "renderer/spectrum/wavelengths.h"

namespace facet::render {

struct EnvSample {
  Vec3 dir;       ///< world direction towards the environment
  float pdf = 0;  ///< solid-angle density; 0: failed
};

/// The random numbers of one environment sample: 32 bits and a coin each to choose a row and
/// a column (a lat-long map's alias tables; unused by the constant environment), and a point
/// in [0,1)² for the direction within the texel.
struct EnvRandom {
  uint32_t row_bits = 0, col_bits = 0;
  float row_coin = 0, col_coin = 0;
  Vec2 pos;
};

/// An environment's spectra at one path's four wavelengths (Environment::bind): every
/// radiance it returns on that path is a mix of these with its own weights — so the lookup
/// of D65 and the RGB basis curves is done once per path, not at every vertex.
struct EnvSpectra {
  std::array<SampledSpectrum, 3> basis{};
};

class Environment {
 public:
  virtual ~Environment() = default;
  /// The spectra eval() and its companions combine, at these wavelengths.
  virtual void bind(const SampledSpectrum& lambda, EnvSpectra& s) const = 0;
  /// Radiance arriving from direction `dir` (unit, pointing away from the scene).
  virtual void eval(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const = 0;
  virtual EnvSample sample(const EnvRandom& u) const = 0;
  virtual float pdf(const Vec3& dir) const = 0;
  /// sample() and eval() of the sampled direction in one go (maps skip a direction → texel
  /// conversion).
  virtual EnvSample sample_eval(const EnvRandom& u, const EnvSpectra& s, SampledSpectrum& out) const {
    EnvSample r = sample(u);
    if (r.pdf > 0) eval(r.dir, s, out);
    return r;
  }
  /// eval() and pdf() of one direction in one go; returns the pdf.
  virtual float eval_pdf(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const {
    eval(dir, s, out);
    return pdf(dir);
  }
  /// bind() then eval(), for one-off queries (tests, tools).
  SampledSpectrum radiance(const Vec3& dir, const SampledSpectrum& lambda) const {
    EnvSpectra s;
    bind(lambda, s);
    SampledSpectrum out;
    eval(dir, s, out);
    return out;
  }
};

class ConstantEnvironment final : public Environment {
 public:
  explicit ConstantEnvironment(Spectrum radiance) : radiance_(std::move(radiance)) {}
  void bind(const SampledSpectrum& lambda, EnvSpectra& s) const override;
  void eval(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const override { out = s.basis[0]; }
  EnvSample sample(const EnvRandom& u) const override;
  float pdf(const Vec3& dir) const override;

 private:
  Spectrum radiance_;
};

/// A lat-long map. A texel is chosen with probability ∝ its luminance × its solid angle (a row
/// by an alias table over the rows, then a column by the row's own alias table: O(1), and
/// the bright rows' tables stay in cache), and the direction uniformly in its solid angle
/// (cos θ uniform between the row's edges, φ uniform across the column), so the density is
/// piecewise constant in solid angle: one table lookup, no division by sin θ, and exactly
/// zero on black texels.
class LatLongEnvironment final : public Environment {
 public:
  /// image: linear RGB (≥ 0, finite; errors name `source`); scale multiplies it;
  /// rotate_deg turns it about the y axis.
  LatLongEnvironment(const Image& image, float scale, float rotate_deg, const std::string& source);
  void bind(const SampledSpectrum& lambda, EnvSpectra& s) const override;
  void eval(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const override;
  EnvSample sample(const EnvRandom& u) const override;
  float pdf(const Vec3& dir) const override;
  EnvSample sample_eval(const EnvRandom& u, const EnvSpectra& s, SampledSpectrum& out) const override;
  float eval_pdf(const Vec3& dir, const EnvSpectra& s, SampledSpectrum& out) const override;
  /// The texel (column, row) a direction falls in, consistent with sample(): the row and
  /// column edges are compared against the same tables the sampler draws between.
  uint32_t texel_of(const Vec3& dir) const;

 private:
  void texel_radiance(uint32_t texel, const EnvSpectra& s, SampledSpectrum& out) const;
  struct Choice {
    uint32_t x, y;
  };
  Choice choose_texel(const EnvRandom& u) const;
  Vec3 direction_in(Choice c, Vec2 u) const;
  /// sample() and the texel it chose (its record index; unset if the sample failed).
  EnvSample sample_texel(const EnvRandom& u, uint32_t& texel) const;
  int width_, height_;
  float rotate_;
  bool gray_ = false;            ///< every texel has r = g = b: its spectrum is value × D65
  /// Per texel (row-major), one record of stride_ floats read together: the solid-angle
  /// density of sample(), then scale × its value (gray: stride 2) or RGB (stride 4).
  std::vector<float> texels_;
  size_t stride_ = 2;
  float texel_pdf(uint32_t texel) const { return texels_[stride_ * texel]; }
  AliasTable rows_;
  std::vector<AliasTable::Bin> columns_;  ///< each row's alias table over its columns
  std::vector<float> row_cos_;   ///< cos θ at the row edges: height + 1 values, 1 → −1
  std::vector<float> col_cos_, col_sin_;  ///< cos φ, sin φ at the column edges (width + 1, rotated)
  Spectrum d65_ = Spectrum::d65(1.f);  ///< D65 of luminance 1; bind() multiplies it by rgb_basis
};

/// Lat-long map from a file (EXR, HDR, PNG, ... through OpenImageIO).
std::unique_ptr<Environment> load_latlong_environment(const std::string& path, float scale, float rotate_deg);

}  // namespace facet::render
