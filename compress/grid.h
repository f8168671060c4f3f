// The Rusinkiewicz fit grid of the factored model (METHOD.md "Pipeline" step 1) and the 1-D
// axes its tables live on. An Axis is a list of node positions over [lo, hi], uniform or with
// square-root spacing (θ = lo + (hi − lo)·u², as MERL's θh bins, REFERENCES.md §2), with the
// nodes either at cell centres (the fit axes: no node sits on a pole or on the horizon) or at
// both ends (the G axis, whose last node is the horizon). Tables are linearly interpolated
// between nodes in the axis's own coordinate u; a periodic axis (φh, period hi − lo) wraps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace facet::compress {

enum class Spacing : uint8_t { Uniform = 0, Sqrt = 1 };
enum class Nodes : uint8_t { CellCentres = 0, Endpoints = 1 };

/// Linear interpolation position: value = (1 − t)·table[i0] + t·table[i1].
struct Lerp {
  int i0 = 0, i1 = 0;
  float t = 0;
};

struct Axis {
  int n = 1;
  float lo = 0, hi = 1;
  Spacing spacing = Spacing::Uniform;
  Nodes nodes = Nodes::CellCentres;
  bool periodic = false;  ///< wraps with period hi − lo (φh); needs CellCentres

  /// Position of node i.
  double node(int i) const;
  /// Width of the cell around node i (for quadrature and the volume form of non-uniform axes).
  double cell_width(int i) const;
  /// Interpolation weights at x (clamped to the ends unless periodic).
  Lerp lerp(float x) const;
  /// Cell boundaries of node i (lo, hi edges) in x.
  void cell_edges(int i, double& a, double& b) const;
  std::string describe() const;

  /// u ∈ [0, 1] ↔ x.
  double to_x(double u) const;
  double to_u(double x) const;
};

/// The 4-D grid: samples at the nodes of (θh, φh, θd, φd), flat index
/// ((ih·nφh + jh)·nθd + id)·nφd + kd; plus the axes of the G table: elevation θ (g) and, for
/// anisotropic shadowing, the direction's azimuth φ (g_phi: periodic over [0, π), one node —
/// the default — for a G of elevation only). The G table is [θ node][φ node].
struct GridSpec {
  Axis theta_h, phi_h, theta_d, phi_d, g;
  Axis g_phi{1, 0.f, 3.14159265358979f, Spacing::Uniform, Nodes::CellCentres, true};
  size_t g_size() const { return size_t(g.n) * size_t(g_phi.n); }
  size_t size() const {
    return size_t(theta_h.n) * size_t(phi_h.n) * size_t(theta_d.n) * size_t(phi_d.n);
  }
  size_t d_size() const { return size_t(theta_h.n) * size_t(phi_h.n); }
  std::string describe() const;
};

/// Validate a grid (sizes 1..4096, ranges inside [0, π], φh periodic with a period π/k that
/// divides the circle); throws naming `what`.
void validate_grid(const GridSpec& g, const std::string& what);

}  // namespace facet::compress
