// Reading, checking and writing the fields of an RGL .bsdf file (see rgl_tables.h). The field
// set and shapes are those powitacq and Mitsuba 3 require (REFERENCES.md §1).
#include "brdf/rgl/rgl_tables.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "brdf/rgl/field_checks.h"
#include "brdf/util/error.h"
#include "brdf/vec.h"

namespace facet {

namespace rgl_fields {

const TensorField& expect(const TensorFile& file, const std::string& name, Dtype dtype,
                          size_t ndim, const char* layout) {
  const TensorField& f = file.field(name);
  if (f.dtype != dtype || f.shape.size() != ndim)
    fail(file.path(), ": field '", name, "': expected ", dtype_name(dtype), " ", layout,
         ", found ", dtype_name(f.dtype), " ", f.shape_string());
  return f;
}

void expect_dim(const TensorFile& file, const TensorField& f, size_t dim, uint64_t value,
                const char* what) {
  if (f.shape[dim] != value)
    fail(file.path(), ": field '", f.name, "': dimension ", dim, " is ", f.shape[dim],
         ", expected ", value, " (", what, ")");
}

void expect_table_dims(const std::string& where, const char* name, uint64_t h, uint64_t w) {
  if (h < 2 || w < 2 || h > (1u << 30) || w > (1u << 30))
    fail(where, ": field '", name, "': a 2-D table needs at least 2 x 2 nodes, found ", h, " x ",
         w);
}

// n floats (zeroed). Large buffers are first marked for transparent huge pages, so filling
/// a 100 MB table costs ~50 page faults rather than ~25 000 (the bulk of a load otherwise).
std::vector<float> big_vector(size_t n) {
  std::vector<float> v;
  v.reserve(n);
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  uintptr_t begin = (reinterpret_cast<uintptr_t>(v.data()) + kHuge - 1) & ~(kHuge - 1);
  uintptr_t end = (reinterpret_cast<uintptr_t>(v.data() + n)) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  v.resize(n);
  return v;
}

std::vector<float> read_all(const TensorFile& file, const TensorField& f) {
  std::vector<float> v = big_vector(f.count());  // bounded by the file size (TensorFile)
  file.copy_to(f, 0, v.size(), v.data());
  return v;
}

void check_values(const std::string& where, const char* name, const std::vector<float>& v,
                  bool non_negative) {
  for (size_t i = 0; i < v.size(); ++i) {
    float x = v[i];
    if (!std::isfinite(x))
      fail(where, ": field '", name, "' holds a non-finite value (", x, ") at element ", i);
    if (non_negative && x < 0.f)
      fail(where, ": field '", name, "' holds a negative value (", x, ") at element ", i,
           "; it is a density and must be >= 0");
  }
}

void check_grid(const std::string& where, const char* name, const std::vector<float>& v,
                float lo, float hi, const char* unit) {
  if (v.empty()) fail(where, ": field '", name, "' is empty; it needs at least one value");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] < lo || v[i] > hi)
      fail(where, ": field '", name, "': value ", v[i], " at element ", i, " is outside [", lo,
           ", ", hi, "] ", unit);
    if (i > 0 && !(v[i] > v[i - 1]))
      fail(where, ": field '", name, "' must be strictly increasing (element ", i, " = ", v[i],
           " follows ", v[i - 1], ")");
  }
}

SharedFields expect_shared_fields(const TensorFile& file) {
  SharedFields f;
  f.description = &expect(file, "description", Dtype::U8, 1, "[length] (text)");
  f.theta_i = &expect(file, "theta_i", Dtype::F32, 1, "[Ntheta]");
  f.phi_i = &expect(file, "phi_i", Dtype::F32, 1, "[Nphi]");
  f.ndf = &expect(file, "ndf", Dtype::F32, 2, "[H, W]");
  f.sigma = &expect(file, "sigma", Dtype::F32, 2, "[H, W]");
  f.jacobian = &expect(file, "jacobian", Dtype::U8, 1, "[1]");
  expect_dim(file, *f.jacobian, 0, 1, "one flag byte");
  expect_table_dims(file.path(), "ndf", f.ndf->shape[0], f.ndf->shape[1]);
  expect_table_dims(file.path(), "sigma", f.sigma->shape[0], f.sigma->shape[1]);
  return f;
}

void read_shared_fields(const TensorFile& file, const SharedFields& f, RglTables& t) {
  const auto dbytes = file.bytes(*f.description);
  t.description.assign(reinterpret_cast<const char*>(dbytes.data()), dbytes.size());
  t.theta_i = read_all(file, *f.theta_i);
  t.phi_i = read_all(file, *f.phi_i);
  t.ndf_h = uint32_t(f.ndf->shape[0]);
  t.ndf_w = uint32_t(f.ndf->shape[1]);
  t.ndf = read_all(file, *f.ndf);
  t.sigma_h = uint32_t(f.sigma->shape[0]);
  t.sigma_w = uint32_t(f.sigma->shape[1]);
  t.sigma = read_all(file, *f.sigma);
  file.copy_to(*f.jacobian, 0, 1, &t.jacobian);
}

}  // namespace rgl_fields

using namespace rgl_fields;

int RglTables::reduction() const {
  if (isotropic()) return 1;
  // 0 for a span that is no whole fraction of the circle anywhere near 1, 2 or 4 (a corrupt
  // file's tiny span would overflow the cast; found by fuzzing): check_rgl_tables refuses it.
  const double r = 2.0 * kPiD / (double(phi_i.back()) - phi_i.front());
  if (!(r >= 0.5 && r <= 64.0)) return 0;
  return static_cast<int>(std::rint(r));
}

std::pair<uint32_t, uint32_t> rgl_band_range(const std::vector<float>& bands, float lambda_min,
                                             float lambda_max) {
  if (bands.empty()) return {0, 0};
  uint32_t n = static_cast<uint32_t>(bands.size());
  uint32_t lo = uint32_t(std::lower_bound(bands.begin(), bands.end(), lambda_min) - bands.begin());
  uint32_t ub = uint32_t(std::upper_bound(bands.begin(), bands.end(), lambda_max) - bands.begin());
  uint32_t first = lo > 0 ? lo - 1 : 0;
  uint32_t last = ub < n ? ub : n - 1;
  return {std::min(first, last), last};
}

void check_rgl_tables(const RglTables& t, const std::string& where) {
  constexpr float kTol = 1e-3f;
  check_grid(where, "theta_i", t.theta_i, 0.f, 0.5f * kPi + kTol, "radians");
  check_grid(where, "phi_i", t.phi_i, -kPi - kTol, kPi + kTol, "radians");
  if (!t.isotropic()) {
    double span = double(t.phi_i.back()) - t.phi_i.front();
    int r = t.reduction();
    if (r != 1 && r != 2 && r != 4)
      fail(where, ": field 'phi_i' spans ", span, " rad, i.e. 2pi/", 2 * kPiD / span,
           "; an anisotropic file must cover 2pi, pi or pi/2 (reduction 1, 2 or 4)");
  }
  const size_t np = t.n_phi(), nt = t.n_theta();
  expect_table_dims(where, "ndf", t.ndf_h, t.ndf_w);
  expect_table_dims(where, "sigma", t.sigma_h, t.sigma_w);
  expect_table_dims(where, "vndf", t.vndf_h, t.vndf_w);
  expect_table_dims(where, t.rgb ? "rgb" : "spectra", t.n, t.n);
  auto expect_size = [&](const char* name, size_t have, size_t want) {
    if (have != want) fail(where, ": field '", name, "' has ", have, " values, expected ", want);
  };
  expect_size("ndf", t.ndf.size(), size_t(t.ndf_h) * t.ndf_w);
  expect_size("sigma", t.sigma.size(), size_t(t.sigma_h) * t.sigma_w);
  expect_size("vndf", t.vndf.size(), np * nt * t.vndf_h * t.vndf_w);
  expect_size("luminance", t.luminance.size(), np * nt * t.n * t.n);
  if (!t.rgb) {
    if (t.wavelengths.empty()) fail(where, ": field 'wavelengths' is empty");
    check_grid(where, "wavelengths", t.wavelengths, 1e-3f, 1e6f, "nm");
  }
  if (!t.basis.empty()) {
    if (t.rgb) fail(where, ": RGB tables hold their three channels, not a spectral basis");
    if (t.basis.size() % t.wavelengths.size() != 0)
      fail(where, ": the spectral basis has ", t.basis.size(), " values, not a whole number of ",
           t.wavelengths.size(), "-band vectors");
    if (t.basis_rank() > kMaxBasisRank)
      fail(where, ": the spectral basis has ", t.basis_rank(), " vectors, more than ", kMaxBasisRank);
    check_values(where, "spectral basis", t.basis, false);
  }
  expect_size(t.rgb ? "rgb" : "spectra", t.values.size(), np * nt * t.values_per_node() * t.n * t.n);
  check_values(where, "ndf", t.ndf, true);
  check_values(where, "sigma", t.sigma, true);
  check_values(where, "vndf", t.vndf, true);
  check_values(where, "luminance", t.luminance, true);
  check_values(where, t.rgb ? "rgb" : "spectra", t.values, false);
}

RglTables read_rgl_tables(const TensorFile& file, const LoadOptions& options) {
  const std::string& path = file.path();
  if (!(options.lambda_min <= options.lambda_max))
    fail(path, ": wavelength range [", options.lambda_min, ", ", options.lambda_max,
         "] is empty");
  RglTables t;
  const SharedFields shared = expect_shared_fields(file);
  const auto& vndf = expect(file, "vndf", Dtype::F32, 4, "[Nphi, Ntheta, H, W]");
  const auto& lum = expect(file, "luminance", Dtype::F32, 4, "[Nphi, Ntheta, N, N]");

  const uint64_t np = shared.phi_i->shape[0], nt = shared.theta_i->shape[0];
  expect_dim(file, vndf, 0, np, "the number of phi_i values");
  expect_dim(file, vndf, 1, nt, "the number of theta_i values");
  expect_dim(file, lum, 0, np, "the number of phi_i values");
  expect_dim(file, lum, 1, nt, "the number of theta_i values");
  expect_dim(file, lum, 3, lum.shape[2], "luminance tables are square");
  const uint64_t n = lum.shape[2];
  expect_table_dims(path, "luminance", n, n);
  expect_table_dims(path, "vndf", vndf.shape[2], vndf.shape[3]);

  const TensorField* values = file.find("spectra");
  t.rgb = values == nullptr;
  if (t.rgb) {
    if (!file.find("rgb"))
      fail(path, ": missing field 'spectra' (spectral files) or 'rgb' (RGB files)");
    values = &expect(file, "rgb", Dtype::F32, 5, "[Nphi, Ntheta, 3, N, N]");
    expect_dim(file, *values, 2, 3, "three colour channels");
    if (const TensorField* v = file.find("valid"); v && v->dtype != Dtype::U8)
      fail(path, ": field 'valid': expected a bit-packed u8 mask, found ", dtype_name(v->dtype));
  } else {
    values = &expect(file, "spectra", Dtype::F32, 5, "[Nphi, Ntheta, Nlambda, N, N]");
    const auto& wl = expect(file, "wavelengths", Dtype::F32, 1, "[Nlambda]");
    expect_dim(file, *values, 2, wl.shape[0], "the number of wavelengths");
  }
  expect_dim(file, *values, 0, np, "the number of phi_i values");
  expect_dim(file, *values, 1, nt, "the number of theta_i values");
  expect_dim(file, *values, 3, n, "the luminance table size");
  expect_dim(file, *values, 4, n, "the luminance table size");

  // Shapes agree with each other and with the file size: now copy the data out.
  read_shared_fields(file, shared, t);
  t.vndf_h = uint32_t(vndf.shape[2]);
  t.vndf_w = uint32_t(vndf.shape[3]);
  t.vndf = read_all(file, vndf);
  t.n = uint32_t(n);
  t.luminance = read_all(file, lum);
  if (t.rgb) {
    t.file_band_count = 3;
    t.values = read_all(file, *values);
    if (const TensorField* v = file.find("valid")) {
      t.valid.resize(v->count());
      file.copy_to(*v, 0, v->count(), t.valid.data());
    }
  } else {
    std::vector<float> all_bands = read_all(file, file.field("wavelengths"));
    check_grid(path, "wavelengths", all_bands, 1e-3f, 1e6f, "nm");
    auto [b0, b1] = rgl_band_range(all_bands, options.lambda_min, options.lambda_max);
    t.file_band_count = uint32_t(all_bands.size());
    t.first_band = b0;
    t.wavelengths.assign(all_bands.begin() + b0, all_bands.begin() + b1 + 1);
    const uint64_t nb_file = all_bands.size(), nb = b1 - b0 + 1, nn = n * n;
    t.values = big_vector(np * nt * nb * nn);
    for (uint64_t s = 0; s < np * nt; ++s)  // one contiguous block of bands per incidence
      file.copy_to(*values, (s * nb_file + b0) * nn, nb * nn, t.values.data() + s * nb * nn);
  }
  check_rgl_tables(t, path);
  return t;
}

void expand_basis(RglTables& t) {
  if (t.basis.empty()) return;
  const size_t K = t.basis_rank(), nb = t.n_bands(), nn = size_t(t.n) * t.n;
  const size_t slices = t.n_phi() * t.n_theta();
  std::vector<float> spectra = big_vector(slices * nb * nn);
  for (size_t s = 0; s < slices; ++s)
    for (size_t b = 0; b < nb; ++b)
      for (size_t j = 0; j < nn; ++j) {
        float v = 0.f;
        for (size_t k = 0; k < K; ++k) v += t.basis[k * nb + b] * t.values[(s * K + k) * nn + j];
        spectra[(s * nb + b) * nn + j] = std::max(v, 0.f);
      }
  t.values = std::move(spectra);
  t.basis.clear();
}

void write_rgl_file(const std::string& path, const RglTables& tables) {
  check_rgl_tables(tables, path);
  RglTables expanded;
  if (!tables.basis.empty()) {
    expanded = tables;
    expand_basis(expanded);
  }
  const RglTables& t = tables.basis.empty() ? tables : expanded;
  if (!t.rgb && (t.first_band != 0 || t.file_band_count != t.wavelengths.size()) &&
      t.file_band_count != 0)
    fail(path, ": refusing to write a band subset as if it were the whole file");
  const uint64_t np = t.n_phi(), nt = t.n_theta();
  std::vector<TensorWriteField> f;
  f.push_back({"description", Dtype::U8, {t.description.size()}, t.description.data()});
  f.push_back({"phi_i", Dtype::F32, {np}, t.phi_i.data()});
  f.push_back({"theta_i", Dtype::F32, {nt}, t.theta_i.data()});
  f.push_back({"sigma", Dtype::F32, {t.sigma_h, t.sigma_w}, t.sigma.data()});
  f.push_back({"ndf", Dtype::F32, {t.ndf_h, t.ndf_w}, t.ndf.data()});
  f.push_back({"vndf", Dtype::F32, {np, nt, t.vndf_h, t.vndf_w}, t.vndf.data()});
  f.push_back({"luminance", Dtype::F32, {np, nt, t.n, t.n}, t.luminance.data()});
  if (t.rgb) {
    f.push_back({"rgb", Dtype::F32, {np, nt, 3, t.n, t.n}, t.values.data()});
    if (!t.valid.empty()) f.push_back({"valid", Dtype::U8, {t.valid.size()}, t.valid.data()});
  } else {
    f.push_back({"wavelengths", Dtype::F32, {t.wavelengths.size()}, t.wavelengths.data()});
    f.push_back({"spectra", Dtype::F32, {np, nt, t.wavelengths.size(), t.n, t.n},
                 t.values.data()});
  }
  f.push_back({"jacobian", Dtype::U8, {1}, &t.jacobian});
  write_tensor_file(path, f);
}

}  // namespace facet
