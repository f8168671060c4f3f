// MERL isotropic RGB BRDF files (.binary; Matusik et al. 2003, "A Data-Driven Reflectance
// Model"), read and written as REFERENCES.md §2 describes: three int32 dimensions (90, 90,
// 180), then 90·90·180 doubles for red, then green, then blue, indexed by Rusinkiewicz angles
// — θh in square-root spaced bins, θd and φd in linear bins, φd folded onto [0, π) by
// reciprocity — and scaled by 1/1500, 1.15/1500, 1.66/1500 per channel. Negative values mean
// "not measured": such a cell stays no-data (eval returns 0 there and has_data() says false), so
// a fitter can skip it instead of fitting a fake zero. Lookup is nearest-cell, as in MERL's
// reference reader (BRDFRead.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "brdf/brdf.h"

namespace facet {

class MerlBrdf final : public Brdf {
 public:
  static constexpr int kThetaH = 90, kThetaD = 90, kPhiD = 180;
  static constexpr size_t kCells = size_t(kThetaH) * kThetaD * kPhiD;
  /// Channel scale factors (file value × scale = fr), red, green, blue.
  static constexpr double kScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

  /// values: 3·kCells reflectances (already scaled), channel-major like the file; a cell with
  /// a negative value in any channel is no-data.
  MerlBrdf(std::vector<float> values, std::string name);
  size_t memory_bytes() const override { return values_.size() * sizeof(float); }
  /// Read and validate a .binary file (size, dimensions, finite values); errors name the file.
  static std::shared_ptr<const MerlBrdf> load(const std::string& path);

  std::string describe() const override;
  std::span<const float> bands() const override;
  BandKind band_kind() const override { return BandKind::Rgb; }
  void eval(const Vec3& wi, const Vec3& wo, std::span<const float> lambda,
            std::span<float> out) const override;
  void eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const override;
  /// Cosine-weighted hemisphere sampling (pdf cos θo / π).
  BrdfSample sample(const Vec3& wi, Vec2 u) const override;
  float pdf(const Vec3& wi, const Vec3& wo) const override;

  bool isotropic() const override { return true; }
  /// True if the pair lies above the horizon and its cell holds data.
  bool has_data(const Vec3& wi, const Vec3& wo) const override;
  bool cell_valid(size_t cell) const;
  size_t no_data_count() const { return no_data_; }
  /// Scaled value of a cell in channel c (negative = no data).
  float cell_value(int channel, size_t cell) const { return values_[channel * kCells + cell]; }

  /// Flat cell index φd + 180·(θd + 90·θh) of a direction pair (−1 if either is below the
  /// horizon), and of Rusinkiewicz angles (radians; φd any real, folded by reciprocity).
  static long cell_index(const Vec3& wi, const Vec3& wo);
  static size_t cell_index(double theta_h, double theta_d, double phi_d);
  /// Angles at the centre of a cell (φd in [0, π)).
  static void cell_center(size_t cell, double& theta_h, double& theta_d, double& phi_d);

 private:
  std::vector<float> values_;
  std::string name_;
  size_t no_data_ = 0;
};

/// Load a MERL file as a BRDF (a MerlBrdf).
BrdfPtr load_merl(const std::string& path);

/// Whether a MERL header's three dimensions (theta_h, theta_d, phi_d) are each in 1..4096: a
/// file whose first 12 bytes read so is taken as a MERL file (its errors say what is wrong with it).
bool merl_header_plausible(const int32_t dims[3]);
/// The size of the MERL file a plausible header describes: the header and 3 doubles a cell.
uint64_t merl_file_bytes(const int32_t dims[3]);
/// Multi-line summary for `facet info`: format, isotropic RGB, dimensions, no-data cells,
/// value range per channel, file size.
std::string describe_merl(const std::string& path);

/// Write scaled reflectances (3·kCells, channel-major, negative = no data) as a .binary
/// file, atomically (temporary file in the same folder, then rename).
void write_merl(const std::string& path, std::span<const float> values);
/// Tabulate any BRDF on the MERL grid and write it: for each cell, the directions at the
/// cell's centre (φh = 0: the format is isotropic) and RGB = fr at the three nominal channel
/// wavelengths kRgbNominal (610, 550, 465 nm) — a point sample of the spectrum per channel,
/// not its colour (rgb_from_spectrum, which RGL RGB acquisition uses: 95 wavelengths, 30x the
/// time of a conductor's 1.5 M cells, for test inputs that only stand in for measured files);
/// an RGB model writes its own channels. Cells with a direction below the
/// horizon, or with θi or θo beyond max_theta_deg, or where the model has no data (has_data:
/// a MERL file's own holes), are written as no-data (−1), like the holes of the measured files
/// (MERL's gantry did not reach grazing everywhere). `colour`: a spectral model's channels are
/// the colour of its spectrum (rgb_from_spectrum, as RGL RGB acquisition; `facet export`).
void write_merl_from_model(const Brdf& model, const std::string& path, float max_theta_deg = 90.f,
                           bool colour = false);

}  // namespace facet
