// RGL measured BSDF (Dupuy & Jakob 2018, "An Adaptive Parameterization for Efficient Material
// Acquisition and Rendering") as a facet BRDF: spectral and RGB files, isotropic and
// anisotropic (φi reductions 1, 2 and 4, mirrored like Mitsuba 3's `measured` plugin).
//
// Evaluation and sampling follow the reference loader (powitacq, REFERENCES.md §1):
//   u_wm = square(wm) (φm relative to φi if isotropic), sample = vndf.invert(u_wm | φi, θi),
//   fr·cosθo = spectra(sample | φi, θi, λ) · ndf(u_wm) / (4 σ(u_wi)),
// so for the same file and directions eval()·cosθo equals powitacq's value to float precision
// (facet returns fr without the cosine, so it divides by cosθo, floored at 1e-6). RGB files
// clip negative channels to 0 and give fr at λ with rgb_basis() (spectrum.h). Sampling warps
// through the luminance and vndf tables; pdf() is the density sample() draws with. Tables whose
// spectra are a basis across bands (spectral packs, corrected fits; RglTables::basis) keep the
// coefficients and take the sum where a value is looked up: max(0, Σ_k basis_k(λ) c_k), c the
// coefficients interpolated as the spectra would be (equal to interpolating the decoded spectra
// wherever no node around is clamped at 0; below it where one is).
// Elevations use the robust 2·asin(|w − z|/2) (as Mitsuba 3) rather than acos(w.z).
#pragma once

#include <string>

#include "brdf/measured_file.h"
#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/warp2d.h"

namespace facet {

class RglBrdf final : public Brdf {
 public:
  /// Build from checked tables (read_rgl_tables or virtual acquisition); name is the file.
  RglBrdf(RglTables tables, std::string name);

  std::string describe() const override;
  std::span<const float> bands() const override;
  BandKind band_kind() const override { return rgb_ ? BandKind::Rgb : BandKind::Spectral; }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const override;
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;
  /// One inversion of the vndf warp for both (eval() and pdf() each make one).
  float eval_pdf(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                 std::span<float> f) const override;
  /// fr at the sampled direction from the sample's own table position: no inversion at all.
  BrdfSample sample_eval(const Vec3& wi, Vec2 u, std::span<const float> lambda,
                         std::span<float> f) const override;

  /// powitacq's value, fr·cosθo, at every held band (RGB: the three clipped channels).
  void eval_cos_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const;

  bool isotropic() const override { return isotropic_; }
  /// The file's own microfacet distribution (its ndf table at h), so that a virtual acquisition
  /// of the file (export) measures it on the parameterisation it was measured on.
  std::optional<float> ndf(const Vec3& h) const override;
  int reduction() const { return reduction_; }
  /// Bytes of tables held in memory (data and CDFs).
  size_t memory_bytes() const override;
  const std::string& description() const { return description_; }

 private:
  struct Lookup {
    float param[2];  ///< (φi, θi) of the (mirrored) incident direction
    Vec2 sample;     ///< position in the data tables
    float factor;    ///< ndf(u_wm) / (4 σ(u_wi))
  };
  /// A direction pair in the tables' terms: wi and the half vector mirrored into the file's
  /// φi range, their angles and square positions.
  struct Pair {
    Vec3 wi, wm;
    float param[2];  ///< (φi, θi)
    Vec2 u_wi, u_wm;
    float theta_m;
  };
  /// false if either direction is below the horizon or not finite.
  bool pair_of(Vec3 wi, Vec3 wo, Pair& p) const;
  /// Everything eval needs that does not depend on the band; false if fr = 0.
  bool lookup(Vec3 wi, Vec3 wo, Lookup& q) const;
  /// ndf(u_wm) / (4 σ(u_wi)); false if σ = 0 (then fr = 0).
  bool factor_of(Vec2 u_wi, Vec2 u_wm, float& factor) const;
  /// fr at lambda from a table position: values × scale (RGB: clipped, then upsampled).
  void spectra(Vec2 sample, const float* param, float scale, std::span<const float> lambda,
               std::span<float> out) const;
  /// The solid-angle density of sample() from the vndf warp's density at the table position.
  float pdf_of(const Pair& p, Vec2 sample, float vndf_pdf) const;
  /// Mirror wi (and wo) into the φi range the file covers (reduction 2, 4); returns the signs.
  void mirror(Vec3& wi, Vec3* wo, float& sx, float& sy) const;

  std::string name_, description_;
  bool rgb_ = false, isotropic_ = true;
  int reduction_ = 1;
  std::vector<float> bands_;
  Warp2D<0> ndf_, sigma_;
  Warp2D<2> vndf_, luminance_;
  Warp2D<3> values_;  ///< spectra (φi, θi, λ) or rgb (φi, θi, channel); unused in basis form
  Warp2D<2> coefficients_;    ///< basis form: K channels a node (φi, θi)
  std::vector<float> basis_;  ///< [bands, K] when the spectra are a basis (else empty)
  size_t rank_ = 0;           ///< K
  IntervalIndex band_index_;  ///< basis form: the band interval of a wavelength (as values_' last parameter's)
  /// Basis form: the coefficients at a table position, and band b's value from them.
  void coefficients(Vec2 sample, const float* param, float* c) const;
  float band_value(const float* c, size_t b) const;
};

/// Load an RGL .bsdf file (only the bands LoadOptions asks for); errors name the file and field.
BrdfPtr load_rgl(const std::string& path, const LoadOptions& options);
/// Multi-line summary: format, spectral/RGB, isotropy and reduction, incidences, bands, table
/// sizes, file size, description.
std::string describe_rgl(const std::string& path);

}  // namespace facet
