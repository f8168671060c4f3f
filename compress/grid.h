// The Rusinkiewicz fit grid of the factored model (METHOD.md "Pipeline" step 1) and the 1-D
// axes its tables live on. An Axis is a list of node positions over [lo, hi], uniform or with
// square-root spacing (θ = lo + (hi − lo)·u², as MERL's θh bins, REFERENCES.md §2), with the
// nodes either at cell centres (the fit axes: no node sits on a pole or on the horizon) or at
// both ends (the G axis, whose last node is the horizon). Tables are linearly interpolated
// between nodes in the axis's own coordinate u; a periodic axis (φh, period hi − lo) wraps.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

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

// Inline: called seven times per evaluation of the factored model; out of line, its small
// struct result went through the stack and stalled on the store-to-load forwarding.
inline double Axis::to_u(double x) const {
  double s = (x - lo) / (double(hi) - lo);
  if (spacing == Spacing::Sqrt) return std::sqrt(std::max(0.0, s));
  return s;
}

inline Lerp Axis::lerp(float x) const {
  Lerp r;
  if (n <= 1 || !std::isfinite(x)) return r;
  double c;  // continuous node coordinate
  if (periodic) {
    // x − lo reduced into [0, period): a floor, not std::fmod (exact but iterative, the
    // costliest step of a lookup). While the quotient is below 2^30 the floor is exact and
    // the product's rounding is below 1e-7 periods, which the two steps after it take out;
    // beyond (a file's absurdly short period, found by fuzzing), fmod.
    double period = double(hi) - lo;
    double s = double(x) - lo;
    const double q = s / period;
    if (std::abs(q) < 1073741824.0) s -= period * std::floor(q);
    else s = std::fmod(s, period);
    if (s < 0) s += period;
    if (s >= period) s -= period;
    c = s / period * n - 0.5;  // uniform only (validated)
    if (c < 0) c += n;
    int i0 = std::min(int(c), n - 1);
    r.i0 = i0;
    r.i1 = i0 + 1 < n ? i0 + 1 : 0;  // (i0 + 1) mod n, without the integer division
    r.t = float(std::clamp(c - i0, 0.0, 1.0));
    return r;
  }
  double u = to_u(std::clamp(double(x), double(lo), double(hi)));
  c = nodes == Nodes::Endpoints ? u * (n - 1) : u * n - 0.5;
  if (c <= 0) return r;
  if (c >= n - 1) {
    r.i0 = r.i1 = n - 1;
    return r;
  }
  r.i0 = int(c);
  r.i1 = r.i0 + 1;
  r.t = float(c - r.i0);
  return r;
}

/// The 4-D grid: samples at the nodes of (θh, φh, θd, φd), flat index
/// ((ih·nφh + jh)·nθd + id)·nφd + kd; plus the axes of the G table: elevation θ (g) and, for
/// anisotropic shadowing, the direction's azimuth φ (g_phi: periodic over [0, π), one node —
/// the default — for a G of elevation only). The G table is [θ node][φ node]. F lives on the
/// θd nodes, and with f_phi (more than one node: exactly the φd axis's nodes, periodic over
/// [0, π), the period reciprocity gives φd) on (θd, φd): F table [θd node][φd node].
/// The range of a narrowing factor W (grid.narrowing).
constexpr float kMinNarrowing = 0.02f, kMaxNarrowing = 1.f;

struct GridSpec {
  Axis theta_h, phi_h, theta_d, phi_d, g;
  Axis g_phi{1, 0.f, 3.14159265358979f, Spacing::Uniform, Nodes::CellCentres, true};
  Axis f_phi{1, 0.f, 3.14159265358979f, Spacing::Uniform, Nodes::CellCentres, true};
  /// The lobes' narrowing toward grazing (narrowing.h): W per θd node, D looked up at θh' with
  /// tan θh' = tan θh / W(θd) (W linear between θd nodes, clamped at the ends); empty: none
  /// (W ≡ 1, the paper's D(θh, φh)).
  std::vector<float> narrowing;
  /// W at a position on the θd axis (1 without a narrowing table).
  float narrowing_at(const Lerp& td) const {
    return narrowing.empty() ? 1.f : (1 - td.t) * narrowing[td.i0] + td.t * narrowing[td.i1];
  }
  size_t g_size() const { return size_t(g.n) * size_t(g_phi.n); }
  size_t f_size() const { return size_t(theta_d.n) * size_t(f_phi.n); }
  size_t size() const {
    return size_t(theta_h.n) * size_t(phi_h.n) * size_t(theta_d.n) * size_t(phi_d.n);
  }
  size_t d_size() const { return size_t(theta_h.n) * size_t(phi_h.n); }
  std::string describe() const;
};

/// θh of a D node's coordinate θh' at a θd position of W (the inverse of the lookup's warp):
/// tan θh = W · tan θh'.
inline double unwarp_theta_h(double theta_h_prime, double w) {
  return std::atan2(w * std::sin(theta_h_prime), std::cos(theta_h_prime));
}

/// Validate a grid (sizes 1..4096, ranges inside [0, π], φh periodic with a period π/k that
/// divides the circle); throws naming `what`.
void validate_grid(const GridSpec& g, const std::string& what);

}  // namespace facet::compress
