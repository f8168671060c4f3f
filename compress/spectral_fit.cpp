// The spectral bases of a fit (spectral_fit.h): each lobe's tables projected onto bases across
// the bands (spectral_basis.h), the re-fits of what is left free, and the rounding of the tables
// to what an f16 file stores.
#include "compress/spectral_fit.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "compress/half.h"

namespace facet::compress {

bool writes_v8(const Preset& p) { return p.f_max_rank > 0 || p.q_max_rank > 0; }

namespace {

// Which tables a re-fit keeps as they are (those a basis holds).
struct Frozen {
  bool d = false, g = false, f = false, q = false;
};

// A re-fit after a basis projection: every lobe's blocks again but the frozen ones (kept at
// the projected tables), ρs and ρd always; the traces continue the first fit's clock.
void refit_frozen(const Resampled& data, const Preset& preset, Frozen frozen, LobeTables& tables,
                  std::vector<BandFit>& fits, int sweeps = 0) {
  FitterOptions fo = preset.fitter;
  fo.freeze_d = frozen.d;
  fo.freeze_g = frozen.g;
  fo.freeze_f = frozen.f;
  fo.freeze_q = frozen.q;
  fo.warm_start = false;
  fo.max_sweeps = sweeps > 0 ? sweeps : preset.refit_sweeps;
  fo.lobe_round_sweeps = fo.max_sweeps;
  fo.lobe_rounds = 1;
  std::vector<BandFit> refits = fit_bands(data, fo, &tables);
  for (size_t b = 0; b < fits.size(); ++b) {
    continue_fit(fits[b], refits[b]);
    std::vector<BandTables> lobes = refits[b].lobes();
    for (size_t k = 0; k < lobes.size(); ++k) {  // frozen: exactly the projection
      if (frozen.d) lobes[k].D = tables[b][k].D;
      if (frozen.g) lobes[k].G = tables[b][k].G;
      if (frozen.f) lobes[k].F = tables[b][k].F;
      if (frozen.q) lobes[k].Q = tables[b][k].Q;
    }
    tables[b] = lobes;
    fits[b] = std::move(refits[b]);
  }
}

enum class Table { D, F, G, Q };

// The weights of lobe k's D or F entries in every band: table_curvature's (what a change of
// each entry costs the band's fit, exactly for these two blocks), over the band's fit error E,
// so that a band's weighted misfit is the fraction by which the projection raises its E (to
// second order): the rank tolerance of D and F (Preset::rank_tol, f_rank_tol) bounds that. A
// projection weighted so spends its rank where the fit sees the table: on the coloured plastic
// of 195 bands (the RGL acquisition, `default`, log-RMSE on the validation pairs), two
// lobes with rank-4 bases read 0.025 with these weights and the further lobes' F floor
// (fitter.h), 0.040 with the floor (then on every lobe) and unweighted bases, and 0.155 with
// neither; one lobe reads 0.035. Weighting G's basis too (by the diagonal of its Gauss-Newton
// JᵀWJ: G is not quadratic) made that plastic worse, 0.031, so G and Q keep the unweighted one.
std::vector<std::vector<double>> entry_weights(const Resampled& data, const Preset& preset, const LobeTables& tables,
                                               const std::vector<BandFit>& fits, size_t k, Table which) {
  std::vector<std::vector<double>> w(tables.size());
  FitterOptions fo = preset.fitter;
  fo.lobes = int(tables[0].size());
  tbb::parallel_for(size_t(0), tables.size(), [&](size_t b) {
    TableCurvature c = table_curvature(data.samples, data.band(b), fo, tables[b][k]);
    w[b] = which == Table::D ? std::move(c.d) : std::move(c.f);
    const double e = std::max(fits[b].E, 1e-14 * c.e_data);  // an exact fit: float's precision
    const double scale = e > 0 ? 1.0 / e : 0.0;
    for (double& x : w[b]) x *= scale;
  });
  return w;
}

// A spectral basis for one table of lobe k in every band, fitted and projected (the tables
// rebuilt from it, G in the fit's shape); D's and F's weighted by entry_weights. only_if_smaller:
// kept only where it takes fewer bytes than the bands' own tables (a rank near the band count
// does not). Returns whether it was kept.
bool project_on_basis(const Resampled& data, const std::vector<BandFit>& fits, LobeTables& tables, size_t k,
                      Table which, int max_rank, double tol, const Preset& preset, DBasis& out, bool only_if_smaller) {
  const size_t nb = tables.size();
  const bool half = preset.precision == Precision::F16;
  auto table = [&](BandTables& t) -> std::vector<float>& {
    return which == Table::D ? t.D : which == Table::F ? t.F : which == Table::G ? t.G : t.Q;
  };
  std::vector<std::vector<float>> column;
  for (auto& band : tables) column.push_back(table(band[k]));
  std::vector<std::vector<double>> w;
  if (which == Table::D || which == Table::F) w = entry_weights(data, preset, tables, fits, k, which);
  DBasis basis = fit_table_basis(column, max_rank, tol, half, false, half && writes_v8(preset), w.empty() ? nullptr : &w);
  const uint64_t entries = uint64_t(basis.entries);
  if (only_if_smaller && fbrdf_basis_bytes(uint64_t(basis.rank), entries, nb, preset.precision, 8) >=
                             nb * fbrdf_vec_bytes(entries, preset.precision))
    return false;
  for (size_t b = 0; b < nb; ++b) {
    table(tables[b][k]) = reconstruct_d(basis, b);
    if (which == Table::G) project_g_shape(table(tables[b][k]), preset.grid);
  }
  out = std::move(basis);
  return true;
}

}  // namespace

// Spectral bases (spectral_basis.h), each lobe its own. First D's, G's for a G of elevation and
// azimuth (rebuilt in the fit's shape) and (isotropic fits, version 8) F's, then one re-fit of
// the other blocks with the projected tables frozen (ρs, ρd, Q; F and G where they have no
// basis): one re-fit after all the projections, not one after each (the Morpho file's default
// fit spent as long re-fitting as fitting; on isotropic 195-band stand-ins a re-fit between D's
// and F's projections took 1.4 s more for the same error to 0.2 %). Then G's (a G of elevation
// alone) and Q's, with a re-fit of ρs and ρd. F's, G's and Q's bases there are kept only where
// smaller than the bands' own tables: on a 195-band RGL file a band's F, G and Q take 92, 36 and
// 36 bytes (18, 7 and 7 kB of a 50 kB file), and a few shapes serve every band.
std::vector<LobeBases> fit_spectral_bases(const Resampled& data, const Preset& preset, LobeTables& tables,
                                          std::vector<BandFit>& fits) {
  const size_t nb = tables.size(), K = tables.empty() ? 0 : tables[0].size();
  std::vector<LobeBases> bases(K);
  if (nb < 2) return bases;
  const bool d_basis = preset.max_rank > 0, g_basis = preset.g_max_rank > 0 && preset.grid.g_phi.n > 1;
  for (size_t k = 0; k < K; ++k) {
    if (d_basis) project_on_basis(data, fits, tables, k, Table::D, preset.max_rank, preset.rank_tol, preset, bases[k].d, false);
    if (g_basis) project_on_basis(data, fits, tables, k, Table::G, preset.g_max_rank, preset.g_rank_tol, preset, bases[k].g, false);
  }
  bool any_f = false;
  if (preset.f_max_rank > 0)
    for (size_t k = 0; k < K; ++k)
      any_f |= project_on_basis(data, fits, tables, k, Table::F, preset.f_max_rank, preset.f_rank_tol, preset, bases[k].f, true);
  if (g_basis || any_f || (d_basis && preset.refit_after_basis))
    refit_frozen(data, preset, {d_basis, g_basis, any_f, false}, tables, fits);
  if (preset.f_max_rank <= 0) return bases;
  bool any = false;
  if (!g_basis && preset.g_max_rank > 0)
    for (size_t k = 0; k < K; ++k)
      any |= project_on_basis(data, fits, tables, k, Table::G, preset.g_max_rank, preset.g_rank_tol, preset, bases[k].g, true);
  if (!tables[0][0].Q.empty() && preset.q_max_rank > 0)
    any |= project_on_basis(data, fits, tables, 0, Table::Q, preset.q_max_rank, preset.q_rank_tol, preset, bases[0].q, true);
  // Only ρs and ρd left free: two scalars, each sweep their exact minimisers in turn.
  if (any) refit_frozen(data, preset, {d_basis, true, true, true}, tables, fits, 2);
  return bases;
}

// The tables as an f16 file stores them (those not held by a basis, whose rows are rounded
// when it is fitted).
void quantise_tables(LobeTables& tables, const std::vector<LobeBases>& bases) {
  // A version 8 file also holds ρd and every ρs as f16 vectors over the bands.
  if (fbrdf_needs_version_8(bases) && !tables.empty())
    for (size_t k = 0; k < tables[0].size(); ++k)
      for (float BandTables::*rho : {&BandTables::rho_d, &BandTables::rho_s}) {
        std::vector<float> x;
        for (const auto& band : tables) x.push_back(band[k].*rho);
        quantise_half(x);
        for (size_t b = 0; b < tables.size(); ++b) tables[b][k].*rho = x[b];
      }
  for (auto& band : tables)
    for (size_t k = 0; k < band.size(); ++k) {
      if (bases[k].f.rank == 0) quantise_half(band[k].F);
      if (!band[k].Q.empty() && bases[0].q.rank == 0) quantise_half(band[k].Q);
      if (bases[k].g.rank == 0) quantise_half(band[k].G);
      if (bases[k].d.rank == 0) quantise_half(band[k].D);
    }
}

}  // namespace facet::compress
