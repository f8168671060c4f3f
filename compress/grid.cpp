// Axes and the Rusinkiewicz fit grid (see grid.h).
#include "compress/grid.h"

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"
#include "brdf/vec.h"

namespace facet::compress {

double Axis::to_x(double u) const {
  double s = spacing == Spacing::Sqrt ? u * u : u;
  return lo + (double(hi) - lo) * s;
}


double Axis::node(int i) const {
  if (nodes == Nodes::Endpoints) return n <= 1 ? lo : to_x(double(i) / (n - 1));
  return to_x((i + 0.5) / n);
}

void Axis::cell_edges(int i, double& a, double& b) const {
  if (nodes == Nodes::Endpoints) {
    double h = n <= 1 ? 1.0 : 1.0 / (n - 1);
    a = to_x(std::max(0.0, (i - 0.5) * h));
    b = to_x(std::min(1.0, (i + 0.5) * h));
  } else {
    a = to_x(double(i) / n);
    b = to_x(double(i + 1) / n);
  }
}

double Axis::cell_width(int i) const {
  double a, b;
  cell_edges(i, a, b);
  return b - a;
}

std::string Axis::describe() const {
  return str(n, spacing == Spacing::Sqrt ? " sqrt" : "", " [", lo, ", ", hi, "]");
}

std::string GridSpec::describe() const {
  return str("theta_h ", theta_h.describe(), ", phi_h ", phi_h.describe(), ", theta_d ",
             theta_d.describe(), ", phi_d ", phi_d.describe(), ", G ", g.describe(),
             g_phi.n > 1 ? str(" x phi ", g_phi.describe()) : std::string(),
             f_phi.n > 1 ? str(", F of theta_d x phi_d (", f_phi.n, ")") : std::string(),
             narrowing.empty() ? std::string()
                               : str(", narrowing ", *std::min_element(narrowing.begin(), narrowing.end()), "..",
                                     *std::max_element(narrowing.begin(), narrowing.end())));
}

void validate_grid(const GridSpec& g, const std::string& what) {
  // The azimuths of D and G may span the whole circle (data without the half-turn symmetry).
  auto check = [&](const Axis& a, const char* name, bool circle = false) {
    if (a.n < 1 || a.n > 4096) fail(what, ": grid axis ", name, " has ", a.n, " nodes (expected 1..4096)");
    const float top = circle ? 2 * kPi : kPi;
    if (!(a.lo >= 0.f) || !(a.hi <= top + 1e-5f) || !(a.hi > a.lo))
      fail(what, ": grid axis ", name, " range [", a.lo, ", ", a.hi, "] (expected 0 <= lo < hi <= ",
           circle ? "2 pi)" : "pi)");
    if (a.spacing != Spacing::Uniform && a.spacing != Spacing::Sqrt)
      fail(what, ": grid axis ", name, " has unknown spacing ", int(a.spacing));
    if (a.nodes != Nodes::CellCentres && a.nodes != Nodes::Endpoints)
      fail(what, ": grid axis ", name, " has unknown node placement ", int(a.nodes));
    if (a.periodic && (a.spacing != Spacing::Uniform || a.nodes != Nodes::CellCentres))
      fail(what, ": grid axis ", name, " is periodic but not uniform cell-centred");
  };
  check(g.theta_h, "theta_h");
  check(g.phi_h, "phi_h", true);
  check(g.theta_d, "theta_d");
  check(g.phi_d, "phi_d");
  check(g.g, "G");
  if (g.g.nodes != Nodes::Endpoints || g.g.n < 2) fail(what, ": G axis needs >= 2 end-point nodes");
  // The half vector's azimuth covers the whole circle: D must repeat a whole number of times
  // around it (period π/k), or it jumps at φh = ±π and ∫D cos (d_cos_integral) has no simple form.
  if (!g.phi_h.periodic) fail(what, ": grid axis phi_h must be periodic (the half vector's azimuth wraps)");
  double periods = 2 * kPiD / (double(g.phi_h.hi) - g.phi_h.lo);
  if (!(periods <= 8192))  // k ≤ 4096: as many periods as an axis may have nodes
    fail(what, ": grid axis phi_h has period ", g.phi_h.hi - g.phi_h.lo, " (range [", g.phi_h.lo, ", ", g.phi_h.hi,
         "]), shorter than pi/4096");
  if (std::abs(periods - std::round(periods)) > 1e-4 * periods)
    fail(what, ": grid axis phi_h has period ", g.phi_h.hi - g.phi_h.lo, " (range [", g.phi_h.lo, ", ", g.phi_h.hi,
         "]), which does not divide 2 pi (", periods, " periods; expected pi/k for a whole k)");
  check(g.f_phi, "F phi");
  if (g.f_phi.n > 1 && (!g.f_phi.periodic || g.f_phi.lo != 0.f || std::abs(g.f_phi.hi - kPi) > 1e-5f ||
                        g.f_phi.n != g.phi_d.n || g.phi_d.lo != 0.f || std::abs(g.phi_d.hi - kPi) > 1e-5f ||
                        g.phi_d.spacing != Spacing::Uniform || g.phi_d.nodes != Nodes::CellCentres ||
                        g.f_size() > 65535))
    fail(what, ": F's azimuth axis must be periodic over [0, pi) with the phi_d axis's nodes (",
         g.phi_d.describe(), ", uniform cell centres over [0, pi]) and F at most 65535 entries, got ", g.f_phi.describe());
  check(g.g_phi, "G phi", true);
  if (!g.narrowing.empty()) {
    if (g.narrowing.size() != size_t(g.theta_d.n))
      fail(what, ": the narrowing table has ", g.narrowing.size(), " entries, expected one per theta_d node (",
           g.theta_d.n, ")");
    for (float w : g.narrowing)
      if (!(w >= kMinNarrowing && w <= kMaxNarrowing))
        fail(what, ": a narrowing factor is ", w, " (expected ", kMinNarrowing, " to ", kMaxNarrowing, ")");
  }
  if (!g.g_phi.periodic || g.g_phi.lo != 0.f ||
      (std::abs(g.g_phi.hi - kPi) > 1e-5f && std::abs(g.g_phi.hi - 2 * kPi) > 1e-5f) || g.g_phi.n > 128)
    fail(what, ": G's azimuth axis must be periodic over [0, pi) or [0, 2 pi) with 1..128 nodes, got ",
         g.g_phi.describe());
}

}  // namespace facet::compress
