// Spectral complex refractive indices η(λ) = n(λ) + i·k(λ) of metals, for the microfacet
// conductors. The data are the named spectra "metal-Au-eta", "metal-Au-k", ... of pbrt-v4
// (src/pbrt/util/spectrum.cpp), tabulated on 56 wavelengths from 298.8 nm to 885.6 nm; see
// metal_ior.cpp for the table and its limits.
#pragma once

#include <string>
#include <vector>

#include "brdf/spectrum.h"

namespace facet {

struct ComplexIor {
  SpectrumTable eta, k;
};

/// Index of a named metal: "gold", "silver", "copper", "aluminium" (also "au", "ag", "cu",
/// "al", "aluminum"). Unknown names throw, listing the known ones.
ComplexIor metal_ior(const std::string& name);
std::vector<std::string> metal_names();

}  // namespace facet
