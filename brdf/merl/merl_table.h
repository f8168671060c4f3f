// The MERL .binary parser with the table's dimensions as a parameter. Internal to brdf/merl/:
// MerlBrdf::load and describe_merl call it with the format's own 90 × 90 × 180 (all a MERL
// reader accepts), and the reduced-MERL fuzz target (fuzz/target_merl_reduced.cpp) with a
// small table, so that the same checks (header, size, every value) run thousands of times a
// second instead of a few (a full table is 35 MB).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace facet::merl_detail {

/// A MERL table's dimensions: θh, θd and φd bins.
struct TableDims {
  int theta_h, theta_d, phi_d;
  size_t cells() const { return size_t(theta_h) * size_t(theta_d) * size_t(phi_d); }
};

/// Read and validate the file at `path` as a MERL table of `dims`: its size against its
/// header's, the header against `dims`, every value finite and in float range. Returns the
/// 3·cells scaled reflectances, channel-major (−1: no data); `file_size` gets the file's size.
/// Errors name the file, what was expected and what was found.
std::vector<float> read_table(const std::string& path, const TableDims& dims, uint64_t* file_size = nullptr);

}  // namespace facet::merl_detail
