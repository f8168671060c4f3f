// Reflectance of a planar thin-film stack by the characteristic-matrix (transfer-matrix)
// method of Abelès (Born & Wolf, "Principles of Optics", §1.6; Macleod, "Thin-Film Optical
// Filters", ch. 2): incidence medium → layers (index, thickness) → semi-infinite substrate,
// coherent within the stack, s and p polarisation computed separately and averaged
// (unpolarised light). Indices may be complex (absorbing films); computed in double.
#pragma once

#include <complex>
#include <vector>

namespace facet {

struct ThinFilmLayer {
  std::complex<double> n;  ///< refractive index (k ≥ 0 absorbs)
  double thickness_nm;
};

class ThinFilmStack {
 public:
  ThinFilmStack(double n_incident, std::vector<ThinFilmLayer> layers, std::complex<double> n_substrate);
  /// Unpolarised reflectance for light arriving from the incidence medium at angle θ
  /// (cos θ clamped to [0, 1]; cos θ = 0 gives 1), wavelength λ in nm.
  double reflectance(double cos_theta, double lambda_nm) const;
  /// The general complex-arithmetic path (reflectance() uses a faster real one when all
  /// indices are real and none is below the incidence medium's).
  double reflectance_complex(double cos_theta, double lambda_nm) const;
  const std::vector<ThinFilmLayer>& layers() const { return layers_; }

 private:
  bool real_ = false;
  double n0_;
  std::vector<ThinFilmLayer> layers_;
  std::complex<double> ns_;
};

}  // namespace facet
