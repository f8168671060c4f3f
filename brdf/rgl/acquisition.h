// Virtual acquisition: measure any facet BRDF (usually an analytic model) into the tables of an
// RGL .bsdf file the way Dupuy & Jakob 2018's pipeline builds one, as Falcor's RGLAcquisition
// does for isotropic materials (REFERENCES.md §1), extended to anisotropic ones:
//  1. NDF D on an (φ, θ) grid of the unit square: the model's own ndf() if it has one, else
//     the leading eigenvector of the retro-reflection kernel (Dupuy et al. 2015, 4 power
//     iterations); normalised so that ∫ D(h) cos θh dh = 1;
//  2. projected area σ(w) = ∫ max(0, h·w) D(h) dh, integrated over the tabulated D;
//  3. θi chosen so that σ (averaged over φ) is evenly spaced from θ = 0 to θ = π/2; φi evenly
//     over 2π/reduction (anisotropic) or the single value 0 (isotropic);
//  4. VNDF per incidence: J(u)·max(0, wi·h(u))·D(u)/σ(wi) on its own grid (J = 2π²·u.x·sin θh);
//  5. data: the N × N grid nodes ξ warped through the VNDF to h, wo = reflect(wi, h), storing
//     fr(wi, wo)·cos θo·4σ(wi)/D(h) (0 below the horizon) for every band (or RGB channel: of
//     a spectral model, the linear-sRGB colour under D65 of its spectrum, rgb_from_spectrum of
//     brdf/spectrum.h, which the reader's upsampling gives back), so that the reader's
//     ndf/(4σ) factor gives fr·cos θo back exactly at the nodes; the luminance table holds the
//     same values reduced to luminance (spectral: CIE 1931 ȳ weights; RGB: Rec. 709) for the
//     sampling warp.
// Directions are clamped to cos θ ≥ 1e-4 when the model (its D included) is evaluated, so
// grazing nodes are not measured as zero (as Falcor does). Incidences run in parallel (TBB),
// deterministically.
#pragma once

#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "brdf/rgl/rgl_tables.h"

namespace facet {

struct AcquisitionSettings {
  bool rgb = false;        ///< write rgb (3 channels) instead of spectra
  bool isotropic = false;  ///< one φi; the half vector's φ is stored relative to φi
  int reduction = 1;       ///< anisotropic: φi covers 2π/reduction (1, 2 or 4); 2 and 4 are
                           ///< refused for a model without that symmetry (checked at sample pairs)
  int n_phi_i = 16, n_theta_i = 8;
  int ndf_theta = 128, ndf_phi = 128;  ///< ndf and sigma tables (isotropic: 2 φ rows)
  int vndf_res = 128;                  ///< vndf tables are vndf_res²
  int data_res = 32;                   ///< spectra / rgb / luminance tables are data_res²
  std::vector<float> wavelengths;      ///< spectral bands (nm), ascending
  std::string description;
  bool progress = true;
};

/// "database": like the RGL database's spectral files — 195 bands over 360–1000 nm, 8 θi,
/// data 32², vndf 128², ndf/sigma 128² (isotropic 2 × 128), 16 φi when anisotropic (≈ 111 MB).
/// "small": 8 bands over 400–700 nm, 6 θi, 8 φi, data 16², vndf 32², ndf/sigma 32² — about
/// 0.65 MB, for tests. Unknown names throw.
AcquisitionSettings acquisition_preset(const std::string& name, bool rgb, bool isotropic);

/// Measure the model into RGL tables (checked; write them with write_rgl_file).
RglTables acquire_rgl(const Brdf& model, const AcquisitionSettings& settings);

/// Step 2 alone: σ at every node of a w × h ndf table (x → θ, y → φ; isotropic: σ of the first
/// row, copied to the others), divided by σ(ẑ) of the table as given, which is `norm` (the
/// table over norm integrates to one). Throws if the table integrates to zero.
struct ProjectedArea {
  std::vector<float> sigma;
  float norm = 1.f;
};
ProjectedArea projected_area(const std::vector<float>& ndf, uint32_t w, uint32_t h, bool isotropic);

/// Step 5 alone: `model` measured at the n × n data nodes of every incidence of t, through t's
/// ndf, σ and vndf tables (values and luminance set; RGB tables also their valid mask). A
/// corrected fit is decoded so (compress/corrected_fit.h).
void acquire_values(const Brdf& model, RglTables& t, uint32_t n, bool progress);

/// Step 4 alone: the nv × nv VNDF table of every incidence of t, from its ndf and σ tables and
/// incidence grid (what acquire_rgl stores; a spectral pack recomputes it so, spectral_pack.h).
std::vector<float> vndf_tables(const RglTables& t, uint32_t nv);

/// The luminance weights of spectral bands, as the acquisition's luminance table uses them:
/// ȳ(λ) times the band's width (half the gaps to its neighbours), normalised to sum to one
/// (uniform where no band is visible).
std::vector<double> luminance_weights(const std::vector<float>& wavelengths);

/// CIE 1931 2° ȳ(λ), from the analytic multi-lobe fit of Wyman, Sloan & Shirley 2013 ("Simple
/// Analytic Approximations to the CIE XYZ Color Matching Functions", JCGT 2(2)); accurate to
/// about 1% of the peak, enough for a sampling weight.
float cie_y_bar(float lambda_nm);

}  // namespace facet
