// Spectral packs of RGL files: the basis fit, the writer and the checked reader (see
// spectral_pack.h).
#include "brdf/rgl/spectral_pack.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/field_checks.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"

namespace facet {

using namespace rgl_fields;

namespace {

// Decoded tables a hostile pack could ask for are bounded here (the RGL reader is bounded by
// the file's size; a pack's spectra and vndf are larger than what stores them): 2²⁸ floats.
constexpr uint64_t kMaxDecodedFloats = uint64_t(1) << 28;
constexpr uint32_t kMaxVndfSide = 4096;
// The recomputed vndf costs an ndf lookup a node, so it is bounded harder: 2²³ nodes over every
// incidence (the RGL database's files: 128 incidences × 128² = 2.1e6).
constexpr uint64_t kMaxVndfNodes = uint64_t(1) << 23;
// A file's vndf that differs from the recomputed one by more than this (relative to its
// incidence's largest value) is stored: float rounding of the same formula stays far below.
constexpr double kVndfTolerance = 1e-4;

/// √(band weight) of the norm: 1 (flat), or what the eye sees of the band under D65 — the sum
/// of the linear-sRGB colour weights' magnitudes at λ times the band's width, floored at 1 %
/// of the largest so that no band is left out of the fit.
Eigen::VectorXd norm_weights(const std::vector<float>& wl, bool cie) {
  const size_t nb = wl.size();
  Eigen::VectorXd w = Eigen::VectorXd::Ones(Eigen::Index(nb));
  if (!cie) return w;
  auto eye = [](float lambda) {
    const float x = (lambda - kRgbLambdaMin) / kRgbStep;
    if (!(x >= 0.f) || x > float(kRgbNodes - 1)) return 0.0;
    const int i = std::min(int(x), kRgbNodes - 2);
    const float t = x - float(i);
    double s = 0;
    for (int k = 0; k < 3; ++k)
      s += std::abs((1 - t) * rgb_basis_table::kColour[k][i] + t * rgb_basis_table::kColour[k][i + 1]);
    return s;
  };
  double top = 0;
  for (size_t b = 0; b < nb; ++b) {
    const double lo = b > 0 ? 0.5 * (wl[b] - wl[b - 1]) : 0.0;
    const double hi = b + 1 < nb ? 0.5 * (wl[b + 1] - wl[b]) : 0.0;
    w[Eigen::Index(b)] = eye(wl[b]) * (nb > 1 ? lo + hi : 1.0);
    top = std::max(top, w[Eigen::Index(b)]);
  }
  if (!(top > 0)) return Eigen::VectorXd::Ones(Eigen::Index(nb));  // no visible band
  for (size_t b = 0; b < nb; ++b) w[Eigen::Index(b)] = std::sqrt(std::max(w[Eigen::Index(b)], 0.01 * top));
  return w;
}

/// Band b of node j of incidence s, decoded: max(0, Σ_k basis[k, b] · scale[s, k] · coeff).
inline float decode(const float* basis, size_t nb, const float* scale, const float* coeff, size_t nn, int rank,
                    size_t b, size_t j) {
  float v = 0;
  for (int k = 0; k < rank; ++k) v += basis[size_t(k) * nb + b] * (scale[k] * coeff[size_t(k) * nn + j]);
  return std::max(v, 0.f);
}

/// Largest |a − b| over an incidence's largest |a|, over the incidences.
double largest_relative_difference(const std::vector<float>& a, const std::vector<float>& b, size_t per_slice) {
  double worst = 0;
  for (size_t s = 0; s * per_slice < a.size(); ++s) {
    double top = 0, diff = 0;
    for (size_t j = s * per_slice; j < (s + 1) * per_slice; ++j) {
      top = std::max(top, double(std::abs(a[j])));
      diff = std::max(diff, double(std::abs(a[j] - b[j])));
    }
    if (top > 0) worst = std::max(worst, diff / top);
  }
  return worst;
}

}  // namespace

namespace {

/// The top-K basis of a spectral table set's rows in a norm (see spectral_pack.h): `norm_basis`
/// (nb × K) in the norm's units, `basis` [K, nb] in band units; a row r has coefficients
/// c = norm_basisᵀ (sw ∘ r) and decodes as Σ_k c_k · basis_k.
struct BandBasis {
  Eigen::VectorXd sw;
  Eigen::MatrixXd norm_basis;
  std::vector<float> basis;
  /// The rows of incidence s in the norm's units: nn × nb.
  Eigen::MatrixXd rows(const RglTables& t, size_t s) const {
    const size_t nb = t.n_bands(), nn = size_t(t.n) * t.n;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(nn), static_cast<Eigen::Index>(nb));
    const float* v = t.values.data() + s * nb * nn;
    for (size_t b = 0; b < nb; ++b)
      for (size_t j = 0; j < nn; ++j) a(Eigen::Index(j), Eigen::Index(b)) = double(v[b * nn + j]) * sw[Eigen::Index(b)];
    return a;
  }
};

BandBasis fit_band_basis(const RglTables& t, int K, bool cie_norm) {
  const size_t nb = t.n_bands(), slices = t.n_phi() * t.n_theta();
  BandBasis bb;
  bb.sw = norm_weights(t.wavelengths, cie_norm);
  // Gram matrix of the unit-norm rows (summed in a fixed order, in parallel); its top
  // eigenvectors are the basis in the norm.
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(Eigen::Index(nb), Eigen::Index(nb));
  const Eigen::MatrixXd gram = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, slices), zero,
      [&](const tbb::blocked_range<size_t>& r, Eigen::MatrixXd g) {
        for (size_t s = r.begin(); s < r.end(); ++s) {
          Eigen::MatrixXd a = bb.rows(t, s);
          for (Eigen::Index j = 0; j < a.rows(); ++j) {
            const double n = a.row(j).norm();
            a.row(j) = n > 0 ? Eigen::RowVectorXd(a.row(j) / n) : Eigen::RowVectorXd::Zero(a.cols());
          }
          g.noalias() += a.transpose() * a;
        }
        return g;
      },
      [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return Eigen::MatrixXd(a + b); });
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  bb.norm_basis.resize(Eigen::Index(nb), K);
  for (int k = 0; k < K; ++k) bb.norm_basis.col(k) = eig.eigenvectors().col(Eigen::Index(nb) - 1 - k);
  bb.basis.resize(size_t(K) * nb);
  for (int k = 0; k < K; ++k)
    for (size_t b = 0; b < nb; ++b)
      bb.basis[size_t(k) * nb + b] = float(bb.norm_basis(Eigen::Index(b), k) / bb.sw[Eigen::Index(b)]);
  return bb;
}

}  // namespace

void hold_spectra_as_basis(RglTables& t, int rank, bool cie_norm) {
  check_rgl_tables(t, "spectral tables");
  if (t.rgb || !t.basis.empty()) return;
  const size_t nb = t.n_bands(), slices = t.n_phi() * t.n_theta(), nn = size_t(t.n) * t.n;
  const int K = std::clamp(rank, 1, int(std::min<size_t>(nb, kMaxPackRank)));
  if (size_t(K) >= nb) return;  // no smaller than the spectra themselves
  const BandBasis bb = fit_band_basis(t, K, cie_norm);
  std::vector<float> coeff = big_vector(slices * size_t(K) * nn);
  tbb::parallel_for(size_t(0), slices, [&](size_t s) {
    const Eigen::MatrixXd c = bb.rows(t, s) * bb.norm_basis;  // nn × K
    for (int k = 0; k < K; ++k)
      for (size_t j = 0; j < nn; ++j) coeff[(s * size_t(K) + size_t(k)) * nn + j] = float(c(Eigen::Index(j), k));
  });
  t.values = std::move(coeff);
  t.basis = bb.basis;
}

SpectralPackStats write_spectral_pack(const RglTables& t, const std::string& path,
                                      const SpectralPackOptions& o) {
  check_rgl_tables(t, path);
  if (t.rgb)
    fail(path, ": a spectral pack needs a spectral file; this one holds RGB (three channels, nothing to reduce)");
  if (!t.basis.empty()) fail(path, ": the tables hold a spectral basis already (expand them to pack them)");
  const size_t nb = t.n_bands(), slices = t.n_phi() * t.n_theta(), nn = size_t(t.n) * t.n;
  const int max_rank = int(std::min<size_t>(nb, kMaxPackRank));
  if (o.rank < 1 || o.rank > max_rank)
    fail(path, ": pack rank ", o.rank, " is outside 1 .. ", max_rank, " (the file has ", nb, " bands)");
  const int K = o.rank;
  const BandBasis bb = fit_band_basis(t, K, o.cie_norm);
  const std::vector<float>& basis = bb.basis;

  std::vector<float> scale(slices * size_t(K), 1.f), coeff(slices * size_t(K) * nn);
  std::vector<uint16_t> coeff_half(coeff.size());
  std::vector<double> rel(slices * nn, -1.0);
  tbb::parallel_for(size_t(0), slices, [&](size_t s) {
    const Eigen::MatrixXd c = bb.rows(t, s) * bb.norm_basis;  // nn × K
    for (int k = 0; k < K; ++k) {
      const double top = c.col(k).cwiseAbs().maxCoeff();
      const float sc = top > 0 && std::isfinite(top) ? float(top) : 1.f;
      scale[s * size_t(K) + size_t(k)] = sc;
      for (size_t j = 0; j < nn; ++j) {
        const size_t i = (s * size_t(K) + size_t(k)) * nn + j;
        coeff_half[i] = float_to_half(float(c(Eigen::Index(j), k) / sc));
        coeff[i] = half_to_float(coeff_half[i]);
      }
    }
    // What the reader decodes, against the rows (every band alike).
    const float* v = t.values.data() + s * nb * nn;
    for (size_t j = 0; j < nn; ++j) {
      double e2 = 0, r2 = 0;
      for (size_t b = 0; b < nb; ++b) {
        const float d = decode(basis.data(), nb, scale.data() + s * size_t(K), coeff.data() + s * size_t(K) * nn,
                               nn, K, b, j);
        e2 += double(d - v[b * nn + j]) * (d - v[b * nn + j]);
        r2 += double(v[b * nn + j]) * v[b * nn + j];
      }
      if (r2 > 0) rel[s * nn + j] = std::sqrt(e2 / r2);
    }
  });

  SpectralPackStats st;
  st.rank = K;
  st.bands = nb;
  std::vector<double> kept;
  for (double e : rel)
    if (e >= 0) kept.push_back(e);
  double sum2 = 0;
  for (double e : kept) sum2 += e * e;
  if (!kept.empty()) {
    st.row_rel_rms = std::sqrt(sum2 / double(kept.size()));
    std::nth_element(kept.begin(), kept.begin() + ptrdiff_t(0.99 * double(kept.size() - 1)), kept.end());
    st.row_rel_p99 = kept[size_t(0.99 * double(kept.size() - 1))];
  }
  // The vndf is stored only where the file's is not the one its ndf and σ give.
  if (t.vndf_w == t.vndf_h) {
    st.vndf_rel_diff = largest_relative_difference(t.vndf, vndf_tables(t, t.vndf_w), size_t(t.vndf_w) * t.vndf_h);
    st.vndf_stored = !(st.vndf_rel_diff <= kVndfTolerance);
  } else {
    st.vndf_stored = true;
  }

  const uint64_t np = t.n_phi(), nt = t.n_theta();
  const uint32_t version = kSpectralPackVersion;
  const uint32_t vndf_size[2] = {t.vndf_h, t.vndf_w};
  const std::string norm = o.cie_norm ? "cie" : "flat";
  std::vector<TensorWriteField> f;
  f.push_back({"pack_version", Dtype::U32, {1}, &version});
  f.push_back({"description", Dtype::U8, {t.description.size()}, t.description.data()});
  f.push_back({"phi_i", Dtype::F32, {np}, t.phi_i.data()});
  f.push_back({"theta_i", Dtype::F32, {nt}, t.theta_i.data()});
  f.push_back({"ndf", Dtype::F32, {t.ndf_h, t.ndf_w}, t.ndf.data()});
  f.push_back({"sigma", Dtype::F32, {t.sigma_h, t.sigma_w}, t.sigma.data()});
  f.push_back({"vndf_size", Dtype::U32, {2}, vndf_size});
  if (st.vndf_stored) f.push_back({"vndf", Dtype::F32, {np, nt, t.vndf_h, t.vndf_w}, t.vndf.data()});
  f.push_back({"wavelengths", Dtype::F32, {nb}, t.wavelengths.data()});
  f.push_back({"pack_norm", Dtype::U8, {norm.size()}, norm.data()});
  f.push_back({"pack_basis", Dtype::F32, {uint64_t(K), nb}, basis.data()});
  f.push_back({"pack_scale", Dtype::F32, {np, nt, uint64_t(K)}, scale.data()});
  f.push_back({"pack_coeffs", Dtype::F16, {np, nt, uint64_t(K), t.n, t.n}, coeff_half.data()});
  f.push_back({"jacobian", Dtype::U8, {1}, &t.jacobian});
  write_tensor_file(path, f);
  st.bytes = std::filesystem::file_size(path);
  return st;
}

bool is_spectral_pack(const TensorFile& file) { return file.find("pack_version") != nullptr; }

RglTables read_spectral_pack(const TensorFile& file, const LoadOptions& options, bool as_basis) {
  const std::string& path = file.path();
  if (!(options.lambda_min <= options.lambda_max))
    fail(path, ": wavelength range [", options.lambda_min, ", ", options.lambda_max, "] is empty");
  const auto& ver = expect(file, "pack_version", Dtype::U32, 1, "[1]");
  expect_dim(file, ver, 0, 1, "one version number");
  uint32_t version = 0;
  file.copy_to(ver, 0, 1, &version);
  if (version != kSpectralPackVersion)
    fail(path, ": spectral pack version ", version, " is not one this facet reads (", kSpectralPackVersion, ")");
  const SharedFields shared = expect_shared_fields(file);
  const auto& vsize = expect(file, "vndf_size", Dtype::U32, 1, "[2] (H, W)");
  expect_dim(file, vsize, 0, 2, "the vndf table's height and width");
  const auto& wl = expect(file, "wavelengths", Dtype::F32, 1, "[Nlambda]");
  const auto& basis_f = expect(file, "pack_basis", Dtype::F32, 2, "[K, Nlambda]");
  const auto& scale_f = expect(file, "pack_scale", Dtype::F32, 3, "[Nphi, Ntheta, K]");
  const auto& coeff_f = expect(file, "pack_coeffs", Dtype::F16, 5, "[Nphi, Ntheta, K, N, N]");

  const uint64_t np = shared.phi_i->shape[0], nt = shared.theta_i->shape[0], nb_file = wl.shape[0];
  const uint64_t K = basis_f.shape[0];
  if (K < 1 || K > uint64_t(kMaxPackRank))
    fail(path, ": field 'pack_basis': rank ", K, " is outside 1 .. ", kMaxPackRank);
  expect_dim(file, basis_f, 1, nb_file, "the number of wavelengths");
  expect_dim(file, scale_f, 0, np, "the number of phi_i values");
  expect_dim(file, scale_f, 1, nt, "the number of theta_i values");
  expect_dim(file, scale_f, 2, K, "the basis rank");
  expect_dim(file, coeff_f, 0, np, "the number of phi_i values");
  expect_dim(file, coeff_f, 1, nt, "the number of theta_i values");
  expect_dim(file, coeff_f, 2, K, "the basis rank");
  expect_dim(file, coeff_f, 4, coeff_f.shape[3], "data tables are square");
  const uint64_t n = coeff_f.shape[3];
  expect_table_dims(path, "pack_coeffs", n, n);
  uint32_t vs[2];
  file.copy_to(vsize, 0, 2, vs);
  if (vs[0] < 2 || vs[1] < 2 || vs[0] > kMaxVndfSide || vs[1] > kMaxVndfSide)
    fail(path, ": field 'vndf_size': ", vs[0], " x ", vs[1], " is outside 2 .. ", kMaxVndfSide, " a side");
  const uint64_t slices = np * nt, nn = n * n;
  if (slices * vs[0] * vs[1] > kMaxVndfNodes)
    fail(path, ": field 'vndf_size': ", slices, " incidences of ", vs[0], " x ", vs[1], " vndf nodes are more than ",
         kMaxVndfNodes, " (facet's limit; the RGL database's files have 2.1e6)");
  if (slices * nb_file * nn > kMaxDecodedFloats)
    fail(path, ": field 'pack_coeffs': the spectra decode to more than ", kMaxDecodedFloats,
         " values (facet's limit; the RGL database's files decode to about 2.6e7)");
  const TensorField* vndf = file.find("vndf");
  if (vndf) {
    vndf = &expect(file, "vndf", Dtype::F32, 4, "[Nphi, Ntheta, H, W]");
    expect_dim(file, *vndf, 0, np, "the number of phi_i values");
    expect_dim(file, *vndf, 1, nt, "the number of theta_i values");
    expect_dim(file, *vndf, 2, vs[0], "vndf_size[0]");
    expect_dim(file, *vndf, 3, vs[1], "vndf_size[1]");
  } else if (vs[0] != vs[1]) {
    fail(path, ": field 'vndf_size': a recomputed vndf is square, found ", vs[0], " x ", vs[1],
         " and no 'vndf' field");
  }
  if (const TensorField* nf = file.find("pack_norm"); nf && nf->dtype != Dtype::U8)
    fail(path, ": field 'pack_norm': expected u8 text, found ", dtype_name(nf->dtype));

  // Shapes agree: copy out and check the values.
  RglTables t;
  read_shared_fields(file, shared, t);
  const std::vector<float> all_bands = read_all(file, wl);
  check_grid(path, "wavelengths", all_bands, 1e-3f, 1e6f, "nm");
  const std::vector<float> basis = read_all(file, basis_f), scale = read_all(file, scale_f);
  const std::vector<float> coeff = read_all(file, coeff_f);
  check_values(path, "pack_basis", basis, false);
  check_values(path, "pack_scale", scale, true);
  check_values(path, "pack_coeffs", coeff, false);
  check_values(path, "ndf", t.ndf, true);
  check_values(path, "sigma", t.sigma, true);
  check_grid(path, "theta_i", t.theta_i, 0.f, 0.5f * kPi + 1e-3f, "radians");
  check_grid(path, "phi_i", t.phi_i, -kPi - 1e-3f, kPi + 1e-3f, "radians");

  const int rank = int(K);
  t.n = uint32_t(n);
  const auto [b0, b1] = rgl_band_range(all_bands, options.lambda_min, options.lambda_max);
  const size_t first = b0;  // a plain variable: lambdas cannot capture a structured binding in C++17
  t.file_band_count = uint32_t(nb_file);
  t.first_band = b0;
  t.wavelengths.assign(all_bands.begin() + b0, all_bands.begin() + b1 + 1);
  const size_t nb = t.wavelengths.size();
  t.values = big_vector(slices * (as_basis ? size_t(K) : nb) * nn);
  t.luminance.assign(slices * nn, 0.f);
  if (as_basis) {  // the basis's columns of the bands asked for; coefficients times their scale
    t.basis.resize(size_t(K) * nb);
    for (size_t k = 0; k < K; ++k)
      std::copy_n(basis.begin() + ptrdiff_t(k * nb_file + first), nb, t.basis.begin() + ptrdiff_t(k * nb));
  }
  // Each incidence decoded once, every band of the pack: the luminance from all of them (so a
  // band subset samples as the whole does, the acquisition's weights), the bands asked for kept.
  const std::vector<double> ybar = luminance_weights(all_bands);
  tbb::parallel_for(size_t(0), size_t(slices), [&](size_t s) {
    const float* sc = scale.data() + s * K;
    const float* co = coeff.data() + s * K * nn;
    std::vector<float> row(nb_file);
    for (size_t j = 0; j < nn; ++j) {
      double lum = 0;
      for (size_t b = 0; b < nb_file; ++b) {
        row[b] = decode(basis.data(), nb_file, sc, co, nn, rank, b, j);
        lum += ybar[b] * row[b];
      }
      t.luminance[s * nn + j] = std::isfinite(lum) ? float(lum) : 0.f;
      if (as_basis)
        for (size_t k = 0; k < K; ++k) t.values[(s * K + k) * nn + j] = sc[k] * co[k * nn + j];
      else
        for (size_t b = 0; b < nb; ++b) t.values[(s * nb + b) * nn + j] = row[first + b];
    }
  });
  t.vndf_h = vs[0];
  t.vndf_w = vs[1];
  if (vndf) t.vndf = read_all(file, *vndf);
  else t.vndf = vndf_tables(t, vs[0]);
  check_rgl_tables(t, path);
  return t;
}

SpectralPackStats pack_rgl_file(const std::string& in, const std::string& out, const SpectralPackOptions& options) {
  TensorFile file(in);
  if (is_spectral_pack(file)) fail(in, ": already a spectral pack (unpack it first to pack it again)");
  const RglTables t = read_rgl_tables(file);
  if (t.rgb) fail(in, ": an RGB file (three channels): there is nothing across bands to pack");
  return write_spectral_pack(t, out, options);
}

uint64_t unpack_rgl_file(const std::string& in, const std::string& out) {
  TensorFile file(in);
  if (!is_spectral_pack(file)) fail(in, ": not a spectral pack (no 'pack_version' field); nothing to unpack");
  write_rgl_file(out, read_spectral_pack(file));
  return std::filesystem::file_size(out);
}

std::string describe_spectral_pack(const TensorFile& file) {
  const TensorField& basis = file.field("pack_basis");
  std::string norm = "?";
  if (const TensorField* nf = file.find("pack_norm"); nf && nf->dtype == Dtype::U8) {
    const auto b = file.bytes(*nf);
    norm.assign(reinterpret_cast<const char*>(b.data()), b.size());
  }
  std::ostringstream os;
  os << "spectral pack (facet), version " << kSpectralPackVersion << ": spectra as a rank-"
     << (basis.shape.empty() ? 0 : basis.shape[0]) << " basis over "
     << (basis.shape.size() > 1 ? basis.shape[1] : 0) << " bands (" << norm << " norm), f16 coefficients; vndf "
     << (file.find("vndf") ? "stored" : "recomputed from ndf and sigma");
  return os.str();
}

}  // namespace facet
