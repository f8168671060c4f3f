// The spectral bases of a fit, our extension beyond the paper (compress.cpp calls it between the
// band fits and the model): each lobe's D — and G, and on isotropic data F and the diffuse shape
// Q — held by a basis of a few tables shared by the bands (spectral_basis.h), fitted to the
// per-band fits (D's and F's in the fit's own norm: fitter.h, table_curvature) and projected
// onto, with re-fits of what stays free (fitter.h: freeze_*); then
// the tables rounded as an f16 .fbrdf file stores them (fbrdf_file.h; F or Q bases: version 8).
#pragma once

#include <vector>

#include "compress/fbrdf_file.h"
#include "compress/fitter.h"
#include "compress/presets.h"
#include "compress/resample.h"

namespace facet::compress {

using LobeTables = std::vector<std::vector<BandTables>>;  // [band][lobe]

/// Whether the preset may hold F or Q by a basis, stored in a version 8 file, whose bases keep
/// their coefficients in half precision (an f16 fit rounds them as stored).
bool writes_v8(const Preset& preset);
/// Fit every lobe's bases, project its tables onto them, and re-fit the rest (`fits` continue
/// their traces); returns one LobeBases per lobe (rank 0 where a table keeps its bands' own).
std::vector<LobeBases> fit_spectral_bases(const Resampled& data, const Preset& preset, LobeTables& tables,
                                          std::vector<BandFit>& fits);
/// The tables as an f16 file stores them: those not held by a basis (a basis's rows are rounded
/// when it is fitted) and, for version 8, ρd and every ρs as vectors over the bands.
void quantise_tables(LobeTables& tables, const std::vector<LobeBases>& bases);

}  // namespace facet::compress
