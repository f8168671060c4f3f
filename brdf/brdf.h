// The BRDF interface every material in facet implements: analytic models, measured files
// (RGL .bsdf, MERL .binary) and the compressed factored model alike, so that the renderer and
// the fitter can use any of them interchangeably.
//
// Conventions (all in the local shading frame, z = normal, x = tangent):
//  - eval returns fr WITHOUT the cosine factor; the caller multiplies by cos θo.
//  - wi is the direction the material is conditioned on (the renderer passes the camera-side
//    direction; measured data were acquired conditioned on it); wo is the other direction.
//    Both point away from the surface.
//  - A BRDF is defined for wi.z > 0 and wo.z > 0 and returns 0 otherwise; two_sided() tells
//    the renderer to mirror both directions into the upper hemisphere when wi.z < 0.
//  - Wavelengths are in nanometres. eval() takes any list of wavelengths (the renderer's four
//    hero wavelengths); eval_bands() evaluates every native band at once (for fitting).
//  - sample() draws wo given wi with a solid-angle pdf that pdf(wi, wo) reproduces; the pdf
//    does not depend on wavelength.
//  - eval_pdf() and sample_eval() are the renderer's calls (as pbrt-v4's BSDF::f with PDF and
//    Sample_f, Mitsuba 3's eval_pdf and sample): the same values as eval() with pdf(), and as
//    sample() with eval() of the sampled direction, in one call, so that a model shares what
//    the two have in common (a measured file's table inversion, a half vector's angles). The
//    defaults make the two calls.
//  - All methods are const and thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "brdf/vec.h"

namespace facet {

/// What the values of a BRDF are indexed by.
enum class BandKind {
  Spectral,  ///< bands() are wavelengths in nm; eval at λ interpolates between them
  Rgb,       ///< three linear sRGB channels; eval at λ upsamples with rgb_basis() (spectrum.h)
};

struct BrdfSample {
  Vec3 wo;         ///< sampled direction, local frame
  float pdf = 0;   ///< solid-angle density of wo; 0 means the sample failed (ignore it)
};

class Brdf {
 public:
  virtual ~Brdf() = default;

  /// One line describing the material ("RGL spectral anisotropic: wing.bsdf", "GGX gold ...").
  virtual std::string describe() const = 0;

  /// Native bands: wavelengths in nm (ascending) for spectral data, three nominal channel
  /// wavelengths for RGB data, empty for analytic models that are defined at every λ.
  virtual std::span<const float> bands() const { return {}; }
  virtual BandKind band_kind() const { return BandKind::Spectral; }

  /// fr(wi, wo) at each wavelength in lambda (nm), written to out (same size).
  virtual void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                    std::span<float> out) const = 0;

  /// fr at every native band (out.size() == bands().size()). The default calls eval() with
  /// bands(); measured models override it to skip the per-wavelength lookup.
  virtual void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const;

  /// Draw wo for the given wi from u ∈ [0,1)². pdf == 0 marks a failed sample.
  virtual BrdfSample sample(const Vec3& wi, Vec2 u) const = 0;
  /// Solid-angle density with which sample(wi, ·) produces wo.
  virtual float pdf(const Vec3& wi, const Vec3& wo) const = 0;

  /// eval() into f and pdf() returned, in one call (next-event estimation needs both).
  virtual float eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                         std::span<float> f) const;
  /// sample(), and eval() of the sampled direction into f (left unset if the sample failed).
  virtual BrdfSample sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda,
                                 std::span<float> f) const;

  /// False where the data hold no measurement for this pair (MERL's negative cells): eval
  /// returns 0 there for rendering, and a fitter must skip the pair rather than fit that 0.
  virtual bool has_data(const Vec3& wi, const Vec3& wo) const { return true; }

  /// True if the material looks the same from both sides of the surface.
  virtual bool two_sided() const { return false; }

  /// True if the material is known to be isotropic (its tables hold no azimuth: an isotropic RGL
  /// file, a MERL file, a factored model fitted without one); false where it is anisotropic or
  /// not known (analytic models). Export to MERL, which holds isotropic data only, asks it.
  virtual bool isotropic() const { return false; }

  /// The model's microfacet normal distribution D(h) (∫ D(h) cos θh dh = 1), where it has
  /// one; virtual acquisition tabulates it instead of estimating it from retro-reflection.
  virtual std::optional<float> ndf(const Vec3& h) const { return std::nullopt; }

  /// Bytes of the tables it holds in memory to evaluate and sample (data, CDFs, lookup
  /// tables): what rendering it costs in memory, beside its file's size. 0 for analytic models.
  virtual size_t memory_bytes() const { return 0; }
};

using BrdfPtr = std::shared_ptr<const Brdf>;

/// Convenience: fr at a single wavelength.
float eval_at(const Brdf& brdf, const Vec3& wi, const Vec3& wo, float lambda);

/// The wavelengths (nm) a material answers for at eval(): a spectral file its first to last
/// band (nothing is extrapolated), RGB data where their channels are upsampled to spectra
/// (kRgbLambdaMin–kRgbLambdaMax of spectrum.h), a model without bands every λ > 0.
struct WavelengthRange {
  float lo = 0, hi = 0;
  std::string what;  ///< says so, for messages: "[360, 1000] nm (its 195 bands; ...)"
};
WavelengthRange wavelength_range(const Brdf& brdf);
/// Throw unless every λ is a finite positive number within wavelength_range; `source` names
/// the material in the message, `option` the argument the wavelengths came from.
void check_wavelengths(const Brdf& brdf, std::span<const float> lambda, const std::string& source,
                       const std::string& option);

}  // namespace facet
