// Corrected fits: the writer (the correction's least-squares fit) and the checked reader (see
// corrected_fit.h).
#include "compress/corrected_fit.h"

#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/field_checks.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/factored_model.h"
#include "compress/fbrdf_file.h"
#include "compress/half.h"

namespace facet::compress {

using namespace rgl_fields;

namespace {

constexpr double kMaxLogRatio = 4.605170185988091;  // ln 100: the correction's range
constexpr double kRidge = 1e-6;  // pulls a correction node no data node reaches to 0 (a ratio of 1)
// Decoding measures the fit at every node, so the nodes are bounded before any work: 2²² (the
// RGL database's files have 1.3e5), and the decoded values as a spectral pack's are.
constexpr uint64_t kMaxNodes = uint64_t(1) << 22;
constexpr uint64_t kMaxDecodedFloats = uint64_t(1) << 28;
constexpr uint64_t kMaxVndfNodes = uint64_t(1) << 23;
constexpr uint32_t kMaxSide = 4096;

/// Node x of N, on the correction's M-node axis: the cell's first node k0 and the weight t of
/// the next (the data nodes and the correction's both span [0, 1]).
void on_axis(uint32_t x, uint32_t n, uint32_t m, uint32_t& k0, double& t) {
  const double f = double(x) / double(n - 1) * double(m - 1);
  k0 = std::min(uint32_t(f), m - 2);
  t = f - double(k0);
}

/// The correction's log ratio at data node (x, y) of an N × N table, from one incidence's M × M.
double correction_at(const float* c, uint32_t m, uint32_t n, uint32_t x, uint32_t y) {
  uint32_t x0, y0;
  double tx, ty;
  on_axis(x, n, m, x0, tx);
  on_axis(y, n, m, y0, ty);
  auto at = [&](uint32_t X, uint32_t Y) { return double(c[size_t(Y) * m + X]); };
  return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) + ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
}

/// The table set a corrected fit is decoded on: the incidences, the ndf (renormalised to
/// integrate to one), σ and the vndf made from it as the acquisition makes them, no values yet.
RglTables grid_tables(std::string description, std::vector<float> phi_i, std::vector<float> theta_i,
                      std::vector<float> ndf, uint32_t ndf_w, uint32_t ndf_h, uint32_t vndf_side, bool rgb,
                      std::vector<float> wavelengths) {
  RglTables t;
  t.description = std::move(description);
  t.phi_i = std::move(phi_i);
  t.theta_i = std::move(theta_i);
  t.rgb = rgb;
  t.wavelengths = rgb ? std::vector<float>{} : std::move(wavelengths);
  t.file_band_count = uint32_t(t.n_bands());
  t.first_band = 0;
  t.jacobian = 1;
  ProjectedArea a = projected_area(ndf, ndf_w, ndf_h, t.isotropic());
  for (float& v : ndf) v /= a.norm;
  t.ndf = std::move(ndf);
  t.sigma = std::move(a.sigma);
  t.ndf_w = t.sigma_w = ndf_w;
  t.ndf_h = t.sigma_h = ndf_h;
  t.vndf_w = t.vndf_h = vndf_side;
  t.vndf = vndf_tables(t, vndf_side);
  return t;
}

/// Multiply every band and the luminance of t's nodes by exp(correction).
void apply_correction(RglTables& t, const std::vector<float>& corr, uint32_t m) {
  const size_t slices = t.n_phi() * t.n_theta(), nb = t.n_bands(), nn = size_t(t.n) * t.n;
  tbb::parallel_for(size_t(0), slices, [&](size_t s) {
    for (uint32_t y = 0; y < t.n; ++y)
      for (uint32_t x = 0; x < t.n; ++x) {
        const size_t j = size_t(y) * t.n + x;
        const float k = float(std::exp(correction_at(corr.data() + s * m * m, m, t.n, x, y)));
        for (size_t b = 0; b < nb; ++b) t.values[(s * nb + b) * nn + j] *= k;
        t.luminance[s * nn + j] *= k;
      }
  });
}

/// The embedded .fbrdf's bytes (field 'fit', u8 [bytes]).
std::vector<char> fit_bytes_of(const TensorFile& file) {
  const auto b = file.bytes(expect(file, "fit", Dtype::U8, 1, "[bytes] (an .fbrdf)"));
  return std::vector<char>(reinterpret_cast<const char*>(b.data()), reinterpret_cast<const char*>(b.data()) + b.size());
}

}  // namespace

CorrectedFitStats write_corrected_fit(const std::string& measured_path, const std::string& fit_path,
                                      const std::string& out, const CorrectionOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (detect_measured_format(measured_path) != MeasuredFormat::Rgl)
    fail(measured_path, ": not an RGL .bsdf file (a corrected fit is made in an RGL file's own parameterisation)");
  TensorFile file(measured_path);
  if (is_spectral_pack(file) || is_corrected_fit(file))
    fail(measured_path, ": already a ", is_spectral_pack(file) ? "spectral pack" : "corrected fit",
         "; give the plain RGL file it was made from");
  if (!is_fbrdf(fit_path)) fail(fit_path, ": not an .fbrdf file (give a fit of ", measured_path, " written by facet fit)");
  const std::vector<char> fit_bytes = read_fbrdf_file(fit_path);
  auto fit = std::make_shared<FactoredBrdf>(read_fbrdf_bytes(fit_path, fit_bytes).model);
  const bool rgb = fit->band_kind() == BandKind::Rgb;
  const std::vector<float> bands(fit->bands().begin(), fit->bands().end());
  LoadOptions lo;
  if (!rgb && !bands.empty()) {
    lo.lambda_min = bands.front();
    lo.lambda_max = bands.back();
  }
  RglTables ft = read_rgl_tables(file, lo);
  if (ft.rgb != rgb)
    fail(fit_path, ": a fit of ", rgb ? "RGB" : "spectral", " data, and ", measured_path, " is ", ft.rgb ? "RGB" : "spectral");
  if (!rgb) {
    // Every band of the fit is one of the file's (the file loaded over the fit's range keeps a
    // neighbour on each side as well, which the file's evaluation at the fit's bands ignores).
    for (float lambda : bands) {
      const auto it = std::lower_bound(ft.wavelengths.begin(), ft.wavelengths.end(), lambda - 1e-3f);
      if (it == ft.wavelengths.end() || std::abs(*it - lambda) > 1e-3f)
        fail(fit_path, ": its band at ", lambda, " nm is none of ", measured_path, "'s bands: give a fit of that file");
    }
  }
  const uint32_t n = ft.n, m = o.grid;
  if (m < 2 || m > std::min(n, kMaxCorrectionGrid))
    fail(out, ": a correction grid of ", m, " x ", m, " (it takes 2 .. ", std::min(n, kMaxCorrectionGrid),
         ": at most the file's ", n, " x ", n, " data nodes and ", kMaxCorrectionGrid, ")");

  // The ndf as stored: resampled (bilinearly) to at most ndf_side nodes a side, over its
  // largest value, in f16. It only places the nodes (the vndf's warp) and scales them by D/(4σ),
  // which the decoding undoes at the nodes: the fit and the correction are measured through it.
  const float top = *std::max_element(ft.ndf.begin(), ft.ndf.end());
  if (!(top > 0.f) || !std::isfinite(top)) fail(measured_path, ": field 'ndf' has no positive finite value");
  if (o.ndf_side < 2) fail(out, ": an ndf of ", o.ndf_side, " nodes a side (it takes at least 2)");
  const uint32_t ndf_w = std::min(ft.ndf_w, o.ndf_side), ndf_h = std::min(ft.ndf_h, o.ndf_side);
  const Warp2D<0> file_ndf(ft.ndf_w, ft.ndf_h, ft.ndf, {}, Warp2D<0>::Kind::Table);
  std::vector<uint16_t> ndf_half(size_t(ndf_w) * ndf_h);
  std::vector<float> ndf(ndf_half.size());
  for (uint32_t y = 0; y < ndf_h; ++y)
    for (uint32_t x = 0; x < ndf_w; ++x) {
      const size_t i = size_t(y) * ndf_w + x;
      const float d = ndf_w == ft.ndf_w && ndf_h == ft.ndf_h
                          ? ft.ndf[i]
                          : file_ndf.eval({float(x) / float(ndf_w - 1), float(y) / float(ndf_h - 1)}, nullptr);
      ndf_half[i] = float_to_half(std::max(0.f, d) / top);
      ndf[i] = half_to_float(ndf_half[i]);
    }
  const uint32_t nv = std::max(ft.vndf_w, ft.vndf_h);  // the recomputed vndf is square
  const std::string description = ft.description;
  const std::vector<float> phi_i = ft.phi_i, theta_i = ft.theta_i;
  RglTables with_fit = grid_tables(description, phi_i, theta_i, ndf, ndf_w, ndf_h, nv, rgb, bands);
  RglTables with_file = with_fit;
  const RglBrdf measured(std::move(ft), measured_path);
  acquire_values(*fit, with_fit, n, o.progress);
  acquire_values(measured, with_file, n, o.progress);

  // The correction, per incidence: least squares of the bilinear M × M grid to the log ratios.
  const size_t slices = phi_i.size() * theta_i.size(), nn = size_t(n) * n, mm = size_t(m) * m;
  std::vector<float> corr(slices * mm, 0.f);
  std::vector<double> before(slices, 0.0), after(slices, 0.0), count(slices, 0.0);
  tbb::parallel_for(size_t(0), slices, [&](size_t s) {
    std::vector<Eigen::Triplet<double>> tri;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(Eigen::Index(mm));
    std::vector<double> r(nn, 0.0);
    std::vector<uint8_t> ok(nn, 0);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        const size_t j = size_t(y) * n + x;
        const double a = with_file.luminance[s * nn + j], b = with_fit.luminance[s * nn + j];
        if (!(a > 0) || !(b > 0)) continue;
        ok[j] = 1;
        r[j] = std::clamp(std::log(a / b), -kMaxLogRatio, kMaxLogRatio);
        uint32_t x0, y0;
        double tx, ty;
        on_axis(x, n, m, x0, tx);
        on_axis(y, n, m, y0, ty);
        const Eigen::Index idx[4] = {Eigen::Index(y0 * m + x0), Eigen::Index(y0 * m + x0 + 1),
                                     Eigen::Index((y0 + 1) * m + x0), Eigen::Index((y0 + 1) * m + x0 + 1)};
        const double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
        for (int p = 0; p < 4; ++p) {
          rhs[idx[p]] += w[p] * r[j];
          for (int q = 0; q < 4; ++q) tri.emplace_back(idx[p], idx[q], w[p] * w[q]);
        }
      }
    for (size_t i = 0; i < mm; ++i) tri.emplace_back(Eigen::Index(i), Eigen::Index(i), kRidge);
    const Eigen::Index unknowns = Eigen::Index(mm);
    Eigen::SparseMatrix<double> normal(unknowns, unknowns);
    normal.setFromTriplets(tri.begin(), tri.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(normal);
    const Eigen::VectorXd c = ldlt.solve(rhs);
    for (size_t i = 0; i < mm; ++i) {
      const double v = ldlt.info() == Eigen::Success && std::isfinite(c[Eigen::Index(i)]) ? c[Eigen::Index(i)] : 0.0;
      corr[s * mm + i] = half_to_float(float_to_half(float(std::clamp(v, -kMaxLogRatio, kMaxLogRatio))));
    }
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        const size_t j = size_t(y) * n + x;
        if (!ok[j]) continue;
        const double e = r[j] - correction_at(corr.data() + s * mm, m, n, x, y);
        before[s] += r[j] * r[j];
        after[s] += e * e;
        count[s] += 1;
      }
  });
  std::vector<uint16_t> corr_half(corr.size());
  for (size_t i = 0; i < corr.size(); ++i) corr_half[i] = float_to_half(corr[i]);

  const uint32_t version = kCorrectedFitVersion;
  const uint32_t tables[2] = {n, nv};
  std::vector<TensorWriteField> f;
  f.push_back({"corrected_fit_version", Dtype::U32, {1}, &version});
  f.push_back({"description", Dtype::U8, {description.size()}, description.data()});
  f.push_back({"phi_i", Dtype::F32, {phi_i.size()}, phi_i.data()});
  f.push_back({"theta_i", Dtype::F32, {theta_i.size()}, theta_i.data()});
  f.push_back({"ndf", Dtype::F16, {with_fit.ndf_h, with_fit.ndf_w}, ndf_half.data()});
  f.push_back({"tables", Dtype::U32, {2}, tables});
  f.push_back({"fit", Dtype::U8, {fit_bytes.size()}, fit_bytes.data()});
  f.push_back({"correction", Dtype::F16, {phi_i.size(), theta_i.size(), m, m}, corr_half.data()});
  write_tensor_file(out, f);

  CorrectedFitStats st;
  st.bytes = std::filesystem::file_size(out);
  st.fit_bytes = fit_bytes.size();
  st.grid = m;
  st.bands = with_fit.n_bands();
  st.incidences = slices;
  double b2 = 0, a2 = 0, k = 0;
  for (size_t s = 0; s < slices; ++s) b2 += before[s], a2 += after[s], k += count[s];
  st.log_rms_before = k > 0 ? std::sqrt(b2 / k) : 0.0;
  st.log_rms_after = k > 0 ? std::sqrt(a2 / k) : 0.0;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

std::string correction_refusal(const std::string& path) {
  if (detect_measured_format(path) != MeasuredFormat::Rgl) return "not an RGL .bsdf";
  TensorFile f(path);
  if (is_spectral_pack(f)) return "a spectral pack";
  if (is_corrected_fit(f)) return "a corrected fit";
  return "";
}

void check_correctable(const std::string& path, uint32_t grid) {
  if (const std::string why = correction_refusal(path); !why.empty())
    fail(path, ": ", why, " (a corrected fit is made of a plain RGL .bsdf)");
  const TensorFile f(path);
  const TensorField* data = f.find("spectra") ? f.find("spectra") : f.find("rgb");
  const uint64_t n = data && !data->shape.empty() ? data->shape.back() : 0;
  if (grid < 2 || grid > std::min<uint64_t>(n, kMaxCorrectionGrid))
    fail(path, ": a correction grid of ", grid, " x ", grid, " (it takes 2 .. ", std::min<uint64_t>(n, kMaxCorrectionGrid),
         ": at most the file's ", n, " x ", n, " data nodes and ", kMaxCorrectionGrid, ")");
}

bool is_corrected_fit(const TensorFile& file) { return file.find("corrected_fit_version") != nullptr; }

bool is_corrected_fit(const std::string& path) {
  try {  // a file that is no readable tensor file is not one: its own reader says what is wrong
    return detect_measured_format(path) == MeasuredFormat::Rgl && is_corrected_fit(TensorFile(path));
  } catch (const Error&) {
    return false;
  }
}

RglTables read_corrected_fit(const TensorFile& file, const LoadOptions& options, int basis_rank) {
  const std::string& path = file.path();
  if (!(options.lambda_min <= options.lambda_max))
    fail(path, ": wavelength range [", options.lambda_min, ", ", options.lambda_max, "] is empty");
  const auto& ver = expect(file, "corrected_fit_version", Dtype::U32, 1, "[1]");
  expect_dim(file, ver, 0, 1, "one version number");
  uint32_t version = 0;
  file.copy_to(ver, 0, 1, &version);
  if (version != kCorrectedFitVersion)
    fail(path, ": corrected fit version ", version, " is not one this facet reads (", kCorrectedFitVersion, ")");
  const auto& desc_f = expect(file, "description", Dtype::U8, 1, "[bytes] (text)");
  const auto& phi_f = expect(file, "phi_i", Dtype::F32, 1, "[Nphi]");
  const auto& theta_f = expect(file, "theta_i", Dtype::F32, 1, "[Ntheta]");
  const auto& ndf_f = expect(file, "ndf", Dtype::F16, 2, "[H, W]");
  const auto& tables_f = expect(file, "tables", Dtype::U32, 1, "[2] (N, vndf side)");
  expect_dim(file, tables_f, 0, 2, "the data tables' and the vndf's side");
  const auto& corr_f = expect(file, "correction", Dtype::F16, 4, "[Nphi, Ntheta, M, M]");
  const uint64_t np = phi_f.shape[0], nt = theta_f.shape[0];
  expect_dim(file, corr_f, 0, np, "the number of phi_i values");
  expect_dim(file, corr_f, 1, nt, "the number of theta_i values");
  expect_dim(file, corr_f, 3, corr_f.shape[2], "the correction is square");
  expect_table_dims(path, "ndf", ndf_f.shape[0], ndf_f.shape[1]);
  uint32_t tables[2];
  file.copy_to(tables_f, 0, 2, tables);
  const uint32_t n = tables[0], nv = tables[1];
  if (n < 2 || nv < 2 || n > kMaxSide || nv > kMaxSide)
    fail(path, ": field 'tables': ", n, " data nodes and ", nv, " vndf nodes a side are outside 2 .. ", kMaxSide);
  const uint64_t m = corr_f.shape[2], slices = np * nt;
  if (m < 2 || m > std::min<uint64_t>(n, kMaxCorrectionGrid))
    fail(path, ": field 'correction': ", m, " x ", m, " is outside 2 .. ", std::min<uint64_t>(n, kMaxCorrectionGrid));
  if (slices * n * n > kMaxNodes)
    fail(path, ": field 'tables': ", slices, " incidences of ", n, " x ", n, " nodes are more than ", kMaxNodes,
         " (facet's limit; the RGL database's files have 1.3e5)");
  if (slices * nv * nv > kMaxVndfNodes)
    fail(path, ": field 'tables': ", slices, " incidences of ", nv, " x ", nv, " vndf nodes are more than ", kMaxVndfNodes,
         " (facet's limit; the RGL database's files have 2.1e6)");

  const auto desc = file.bytes(desc_f);
  std::string description(reinterpret_cast<const char*>(desc.data()), desc.size());
  std::vector<float> phi_i = read_all(file, phi_f), theta_i = read_all(file, theta_f);
  check_grid(path, "theta_i", theta_i, 0.f, 0.5f * kPi + 1e-3f, "radians");
  check_grid(path, "phi_i", phi_i, -kPi - 1e-3f, kPi + 1e-3f, "radians");
  std::vector<float> ndf = read_all(file, ndf_f);
  check_values(path, "ndf", ndf, true);
  if (!(*std::max_element(ndf.begin(), ndf.end()) > 0.f)) fail(path, ": field 'ndf' is zero everywhere");
  const std::vector<float> corr = read_all(file, corr_f);
  check_values(path, "correction", corr, false);
  for (size_t i = 0; i < corr.size(); ++i)
    if (std::abs(corr[i]) > kMaxLogRatio + 0.01)
      fail(path, ": field 'correction': element ", i, " is ", corr[i], ", outside the log-ratio range +-ln 100");
  const FactoredBrdf fit(read_fbrdf_bytes(path + " (field 'fit')", fit_bytes_of(file)).model);
  const bool rgb = fit.band_kind() == BandKind::Rgb;
  const std::vector<float> all_bands(fit.bands().begin(), fit.bands().end());
  if (!rgb && slices * all_bands.size() * n * n > kMaxDecodedFloats)
    fail(path, ": field 'fit': ", all_bands.size(), " bands decode to more than ", kMaxDecodedFloats,
         " values (facet's limit)");

  RglTables t = grid_tables(std::move(description), std::move(phi_i), std::move(theta_i), std::move(ndf),
                            uint32_t(ndf_f.shape[1]), uint32_t(ndf_f.shape[0]), nv, rgb, all_bands);
  acquire_values(fit, t, n, false);
  apply_correction(t, corr, uint32_t(m));
  if (!rgb) {  // the bands asked for (the luminance stays that of every band, as a pack's)
    const auto [b0, b1] = rgl_band_range(all_bands, options.lambda_min, options.lambda_max);
    const size_t first = b0, nb = size_t(b1) - b0 + 1, nb_all = all_bands.size(), nn = size_t(n) * n;
    if (nb != nb_all) {
      std::vector<float> kept = big_vector(slices * nb * nn);
      for (size_t s = 0; s < slices; ++s)
        std::copy_n(t.values.begin() + ptrdiff_t((s * nb_all + first) * nn), nb * nn, kept.begin() + ptrdiff_t(s * nb * nn));
      t.values = std::move(kept);
      t.wavelengths.assign(all_bands.begin() + ptrdiff_t(first), all_bands.begin() + ptrdiff_t(first + nb));
    }
    t.file_band_count = uint32_t(nb_all);
    t.first_band = uint32_t(first);
    if (basis_rank > 0) hold_spectra_as_basis(t, basis_rank);
  }
  check_rgl_tables(t, path);
  return t;
}

BrdfPtr load_corrected_fit(const std::string& path, const LoadOptions& options) {
  return std::make_shared<RglBrdf>(read_corrected_fit(TensorFile(path), options, kCorrectedFitBasisRank), path);
}

uint64_t unpack_to_rgl(const std::string& in, const std::string& out) {
  if (!is_corrected_fit(in)) return unpack_rgl_file(in, out);
  write_rgl_file(out, read_corrected_fit(TensorFile(in)));
  return std::filesystem::file_size(out);
}

std::string describe_corrected_fit(const std::string& path) {
  TensorFile file(path);
  (void)read_corrected_fit(file);  // every field checked (as loading checks them) before any is described
  const TensorField& corr = expect(file, "correction", Dtype::F16, 4, "[Nphi, Ntheta, M, M]");
  const std::vector<char> fit_bytes = fit_bytes_of(file);
  const FbrdfContents fit = read_fbrdf_bytes(path + " (field 'fit')", fit_bytes);
  const TensorField& ndf = expect(file, "ndf", Dtype::F16, 2, "[H, W]");
  std::ostringstream os;
  os << "corrected fit (facet), version " << kCorrectedFitVersion << ": a factored fit (.fbrdf version " << fit.version
     << ", " << fit_bytes.size() << " bytes, " << fit.model.wavelengths.size()
     << (fit.model.kind == BandKind::Rgb ? " channels" : " bands") << ") measured at the file's " << corr.shape[0] << " x "
     << corr.shape[1] << " incidences through a vndf from the stored ndf (" << ndf.shape[0] << " x " << ndf.shape[1]
     << ", f16), times a luminance correction of " << corr.shape[2] << " x " << corr.shape[3] << " per incidence";
  return os.str();
}

}  // namespace facet::compress
