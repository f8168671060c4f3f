// MERL .binary reader and writer (see merl_brdf.h; REFERENCES.md §2); the parser itself takes
// the table's dimensions (merl_table.h: the format's here, a reduced table in the fuzz target).
#include "brdf/merl/merl_brdf.h"
#include "brdf/merl/merl_table.h"

#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "brdf/angles.h"
#include "brdf/sampling.h"
#include "brdf/spectrum.h"
#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"

namespace facet {

namespace {

constexpr const char* kChannel[3] = {"red", "green", "blue"};
constexpr merl_detail::TableDims kFormat{MerlBrdf::kThetaH, MerlBrdf::kThetaD, MerlBrdf::kPhiD};

std::string cell_name(size_t cell, const merl_detail::TableDims& d = kFormat) {
  size_t ip = cell % size_t(d.phi_d), id = (cell / size_t(d.phi_d)) % size_t(d.theta_d),
         ih = cell / (size_t(d.phi_d) * size_t(d.theta_d));
  return str("cell ", cell, " (theta_h bin ", ih, ", theta_d bin ", id, ", phi_d bin ", ip, ")");
}

}  // namespace

bool merl_header_plausible(const int32_t dims[3]) {
  for (int k = 0; k < 3; ++k)
    if (dims[k] <= 0 || dims[k] > 4096) return false;
  return true;
}

uint64_t merl_file_bytes(const int32_t dims[3]) {
  return 12 + uint64_t(dims[0]) * uint64_t(dims[1]) * uint64_t(dims[2]) * 3 * sizeof(double);
}

namespace merl_detail {

std::vector<float> read_table(const std::string& path, const TableDims& want, uint64_t* file_size) {
  std::error_code ec;
  uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, ": cannot open MERL file (", ec.message(), ")");
  if (file_size) *file_size = size;
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open MERL file");
  if (size < 12) fail(path, ": MERL file too short for its header: ", size, " bytes, need 12");
  int32_t dims[3];
  in.read(reinterpret_cast<char*>(dims), sizeof dims);
  if (!in) fail(path, ": cannot read the MERL header");
  const bool standard = dims[0] == want.theta_h && dims[1] == want.theta_d && dims[2] == want.phi_d;
  const std::string got = str(dims[0], " x ", dims[1], " x ", dims[2]);
  const std::string wanted = str(want.theta_h, " x ", want.theta_d, " x ", want.phi_d);
  const size_t cells = want.cells();
  const uint64_t file_bytes = 12 + uint64_t(cells) * 3 * sizeof(double);
  // A header of plausible dimensions: first whether the file holds what that header says (a
  // file cut short or with bytes after its table is the commonest damage), then the dimensions.
  if (merl_header_plausible(dims)) {
    const uint64_t holds = merl_file_bytes(dims);
    if (size != holds)
      fail(path, ": MERL file size is ", size, " bytes, expected exactly ", holds, " for its header's ", got,
           " (12-byte header + ", dims[0], "*", dims[1], "*", dims[2], "*3 doubles): ",
           size < holds ? str("truncated, ", holds - size, " bytes missing")
                        : str(size - holds, " trailing byte", size - holds == 1 ? "" : "s", " after the table"),
           standard ? "" : str("; and facet reads only ", wanted, " (theta_h, theta_d, phi_d)"));
  }
  if (!standard)
    fail(path, ": MERL dimensions must be ", wanted, " (theta_h, theta_d, phi_d), got ", got);
  if (size != file_bytes)
    fail(path, ": MERL file size is ", size, " bytes, expected exactly ", file_bytes, " (12-byte header + ",
         want.theta_h, "*", want.theta_d, "*", want.phi_d, "*3 doubles)");
  std::vector<double> raw(cells * 3);
  in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(double)));
  if (in.gcount() != std::streamsize(raw.size() * sizeof(double)))
    fail(path, ": MERL file ended early while reading the data");
  std::vector<float> values(raw.size());
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < cells; ++i) {
      double v = raw[c * cells + i];
      if (!std::isfinite(v))
        fail(path, ": non-finite value (", v, ") in the ", kChannel[c], " channel at ", cell_name(i, want),
             ", data index ", c * cells + i);
      double s = v * MerlBrdf::kScale[c];
      if (v >= 0 && s > std::numeric_limits<float>::max())
        fail(path, ": value ", v, " in the ", kChannel[c], " channel at ", cell_name(i, want), " is too large");
      values[c * cells + i] = v < 0 ? -1.f : float(s);
    }
  return values;
}

}  // namespace merl_detail

MerlBrdf::MerlBrdf(std::vector<float> values, std::string name)
    : values_(std::move(values)), name_(std::move(name)) {
  if (values_.size() != 3 * kCells)
    fail("MERL BRDF: need ", 3 * kCells, " values, got ", values_.size());
  for (size_t i = 0; i < kCells; ++i)
    if (!cell_valid(i)) ++no_data_;
}

std::shared_ptr<const MerlBrdf> MerlBrdf::load(const std::string& path) {
  return std::make_shared<MerlBrdf>(merl_detail::read_table(path, kFormat), path);
}

std::string MerlBrdf::describe() const {
  return str("MERL isotropic RGB: ", name_, " (", no_data_, " no-data cells)");
}

std::span<const float> MerlBrdf::bands() const { return {kRgbNominal, 3}; }

bool MerlBrdf::cell_valid(size_t cell) const {
  return values_[cell] >= 0 && values_[kCells + cell] >= 0 && values_[2 * kCells + cell] >= 0;
}

size_t MerlBrdf::cell_index(double theta_h, double theta_d, double phi_d) {
  // θh: square-root spacing, as BRDFRead.cpp: ⌊sqrt(θh / (π/2)) · 90⌋.
  int ih = theta_h <= 0 ? 0 : int(std::sqrt(theta_h / (kPiD / 2)) * kThetaH);
  ih = std::clamp(ih, 0, kThetaH - 1);
  int id = theta_d <= 0 ? 0 : int(theta_d / (kPiD / 2) * kThetaD);
  id = std::clamp(id, 0, kThetaD - 1);
  // φd: reciprocity makes φd and φd + π the same cell; fold onto [0, π).
  double p = std::fmod(phi_d, kPiD);
  if (p < 0) p += kPiD;
  int ip = std::clamp(int(p / kPiD * kPhiD), 0, kPhiD - 1);
  return size_t(ip) + size_t(kPhiD) * (size_t(id) + size_t(kThetaD) * size_t(ih));
}

long MerlBrdf::cell_index(const Vec3& wi, const Vec3& wo) {
  if (!(wi.z > 0 && wo.z > 0)) return -1;
  HalfDiff a = dirs_to_half_diff(wi, wo);
  return long(cell_index(a.theta_h, a.theta_d, a.phi_d));
}

void MerlBrdf::cell_center(size_t cell, double& theta_h, double& theta_d, double& phi_d) {
  size_t ip = cell % kPhiD, id = (cell / kPhiD) % kThetaD, ih = cell / (size_t(kPhiD) * kThetaD);
  double uh = (ih + 0.5) / kThetaH;
  theta_h = uh * uh * (kPiD / 2);
  theta_d = (id + 0.5) / kThetaD * (kPiD / 2);
  phi_d = (ip + 0.5) / kPhiD * kPiD;
}

bool MerlBrdf::has_data(const Vec3& wi, const Vec3& wo) const {
  long c = cell_index(wi, wo);
  return c >= 0 && cell_valid(size_t(c));
}

void MerlBrdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  long c = cell_index(wi, wo);
  if (c < 0 || !cell_valid(size_t(c))) {
    for (auto& v : out) v = 0.f;
    return;
  }
  for (int k = 0; k < 3 && k < int(out.size()); ++k) out[k] = values_[k * kCells + size_t(c)];
}

void MerlBrdf::eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
                    std::span<float> out) const {
  float rgb[3];
  eval_bands(wi, wo, rgb);
  for (size_t k = 0; k < lambda.size(); ++k) {
    float b[3];
    rgb_basis(lambda[k], b);
    out[k] = rgb[0] * b[0] + rgb[1] * b[1] + rgb[2] * b[2];
  }
}

BrdfSample MerlBrdf::sample(const Vec3& wi, Vec2 u) const {
  if (!(wi.z > 0)) return {};
  Vec3 wo = sample_cosine_hemisphere(u);
  float p = cosine_hemisphere_pdf(wo.z);
  if (!(p > 0)) return {};
  return {wo, p};
}

float MerlBrdf::pdf(const Vec3& wi, const Vec3& wo) const {
  return wi.z > 0 ? cosine_hemisphere_pdf(wo.z) : 0.f;
}

BrdfPtr load_merl(const std::string& path) { return MerlBrdf::load(path); }

std::string describe_merl(const std::string& path) {
  uint64_t size = 0;
  std::vector<float> v = merl_detail::read_table(path, kFormat, &size);
  MerlBrdf m(std::move(v), path);
  float lo[3], hi[3];
  for (int c = 0; c < 3; ++c) {
    lo[c] = std::numeric_limits<float>::max();
    hi[c] = 0;
  }
  for (size_t i = 0; i < MerlBrdf::kCells; ++i) {
    if (!m.cell_valid(i)) continue;
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], m.cell_value(c, i));
      hi[c] = std::max(hi[c], m.cell_value(c, i));
    }
  }
  std::string s = str("format: MERL .binary (Matusik et al. 2003)\n",
                      "type: isotropic RGB (bands ", kRgbNominal[0], ", ", kRgbNominal[1], ", ",
                      kRgbNominal[2], " nm nominal)\n",
                      "dimensions: theta_h 90 (square-root spacing) x theta_d 90 x phi_d 180 = ",
                      MerlBrdf::kCells, " cells\n",
                      "no-data cells: ", m.no_data_count(), "\n");
  bool any = m.no_data_count() < MerlBrdf::kCells;
  for (int c = 0; c < 3; ++c)
    s += any ? str("range ", kChannel[c], ": ", lo[c], " .. ", hi[c], " (fr, 1/sr)\n")
             : str("range ", kChannel[c], ": no data\n");
  s += str("file size: ", size, " bytes (", double(size) / (1 << 20), " MiB)");
  return s;
}

void write_merl(const std::string& path, std::span<const float> values) {
  if (values.size() != 3 * MerlBrdf::kCells)
    fail(path, ": write_merl needs ", 3 * MerlBrdf::kCells, " values, got ", values.size());
  std::vector<double> raw(values.size());
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < MerlBrdf::kCells; ++i) {
      float v = values[c * MerlBrdf::kCells + i];
      if (!std::isfinite(v))
        fail(path, ": refusing to write a non-finite value in the ", kChannel[c], " channel at ",
             cell_name(i));
      raw[c * MerlBrdf::kCells + i] = v < 0 ? -1.0 : double(v) / MerlBrdf::kScale[c];
    }
  AtomicFile out(path);
  int32_t dims[3] = {MerlBrdf::kThetaH, MerlBrdf::kThetaD, MerlBrdf::kPhiD};
  out.write(dims, sizeof dims);
  out.write(raw.data(), raw.size() * sizeof(double));
  out.commit();
}

void write_merl_from_model(const Brdf& model, const std::string& path, float max_theta_deg, bool colour) {
  std::vector<float> values(3 * MerlBrdf::kCells);
  const float min_cos = max_theta_deg >= 90.f ? 0.f : std::cos(max_theta_deg * kPi / 180.f);
  const size_t per_h = size_t(MerlBrdf::kThetaD) * MerlBrdf::kPhiD;
  const bool model_rgb = model.band_kind() == BandKind::Rgb;
  const std::vector<float> lambda = colour && !model_rgb ? rgb_node_wavelengths()
                                                         : std::vector<float>(kRgbNominal, kRgbNominal + 3);
  tbb::parallel_for(0, MerlBrdf::kThetaH, [&](int ih) {
    std::vector<float> f(lambda.size());
    for (size_t j = 0; j < per_h; ++j) {
      size_t cell = size_t(ih) * per_h + j;
      double th, td, pd;
      MerlBrdf::cell_center(cell, th, td, pd);
      Vec3 wi, wo;
      half_diff_to_dirs({float(th), 0.f, float(td), float(pd)}, wi, wo);
      float rgb[3] = {-1.f, -1.f, -1.f};
      if (wi.z > min_cos && wo.z > min_cos && model.has_data(wi, wo)) {
        if (model_rgb) {
          model.eval_bands(wi, wo, rgb);  // its own channels, not re-upsampled
        } else if (colour) {
          model.eval(wi, wo, lambda, f);
          rgb_from_spectrum(f, rgb);
          for (float& c : rgb) c = std::max(0.f, c);  // a colour outside the gamut is clipped
        } else {
          model.eval(wi, wo, lambda, rgb);
        }
      }
      for (int c = 0; c < 3; ++c) values[c * MerlBrdf::kCells + cell] = rgb[c];
    }
  });
  write_merl(path, values);
}

}  // namespace facet
