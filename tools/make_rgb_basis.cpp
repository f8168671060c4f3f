// make_rgb_basis: computes the RGB → spectrum basis of brdf/spectrum.h and writes
// brdf/rgb_basis_table.cpp (run: build/bin/make_rgb_basis > brdf/rgb_basis_table.cpp).
//
// The basis: three curves b_R, b_G, b_B tabulated at the 95 nodes of the CIE tables (360, 365,
// ..., 830 nm; renderer/spectrum/cie.h) and linear in between, the solution of
//   minimise   Σ_k Σ_i (b_k[i−1] − 2 b_k[i] + b_k[i+1])² + ε Σ_k Σ_i (b_k[i+1] − b_k[i])²
//   subject to b_R + b_G + b_B = 1 at every node          (a partition of unity: gray is flat,
//                                                          rgb ∈ [0,1]³ gives s ∈ [0,1])
//              b_k ≥ 0 at every node
//              rgb_D65(b_R) = (W_R, 0, 0), rgb_D65(b_G) = (0, W_G, 0)   (b_B follows: W − both)
// where rgb_D65(s) is the linear sRGB (REFERENCES.md §6 matrix) of the reflectance s under D65,
// XYZ = ∫ CMF·D65·s dλ / ∫ ȳ·D65 dλ, integrated exactly for the piecewise-linear tables (each
// 5 nm interval holds a product of three linear functions, a cubic: Simpson's rule is exact),
// and W = rgb_D65(1) is the tables' white. The 3 × 3 matrix is made for the exact D65 white
// point, the 5 nm tables give W = (1.0000946, 0.9999816, 0.9999059): aiming b_k at W_k·e_k lets
// the partition of unity hold exactly; the round trip through the renderer's colours is then
// c → W ∘ c, off by |W − 1| ≤ 9.5e-5, and exact for rgb_from_spectrum, which divides by W.
// ε = (5 nm / 20 nm)²: curvature is penalised below ~20 nm, slope beyond, so the curves are
// smooth where the colour constraints shape them and level off where the CMFs vanish.
//
// Solved once, here, by a primal–dual interior-point method (Mehrotra predictor–corrector) on
// the 285 unknowns, 101 equalities; ~25 iterations, dense (Eigen LU of the 386 × 386 KKT
// matrix). Also written: the 3 × 95 weights of rgb_from_spectrum (the same integrals, divided by
// W), so that brdf/ can measure the colour of a spectrum without the CIE tables.
// The table is checked by tests/renderer/test_rgb_basis.cpp (round trip, non-negativity,
// partition of unity); this program prints what it achieved on stderr.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "brdf/spectrum.h"
#include "renderer/spectrum/cie.h"

namespace cie = facet::render::cie;
static_assert(cie::kSamples == facet::kRgbNodes && cie::kLambdaMin == facet::kRgbLambdaMin &&
              cie::kStep == facet::kRgbStep && cie::kLambdaMax == facet::kRgbLambdaMax,
              "the basis lives on the CIE tables' grid");
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr int kN = cie::kSamples;
constexpr double kEps = 1.0 / 16.0;  // (5 nm / 20 nm)²

/// rgb = A·s for a spectrum s sampled at the nodes: exact integral of CMF × D65 × the node's
/// hat function, through the sRGB matrix, over ∫ȳ·D65.
MatrixXd colour_weights() {
  const float* cmf[3] = {cie::kXBar, cie::kYBar, cie::kZBar};
  MatrixXd xyz = MatrixXd::Zero(3, kN);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i + 1 < kN; ++i)
      for (int node = 0; node < 2; ++node) {
        auto f = [&](double t) {
          double a = (1 - t) * cmf[c][i] + t * cmf[c][i + 1], d = (1 - t) * cie::kD65[i] + t * cie::kD65[i + 1];
          return a * d * (node == 0 ? 1 - t : t);
        };
        xyz(c, i + node) += cie::kStep / 6.0 * (f(0) + 4 * f(0.5) + f(1));
      }
  MatrixXd m(3, 3);
  m << 3.240479, -1.537150, -0.498535, -0.969256, 1.875991, 0.041556, 0.055648, -0.204043, 1.057311;
  return m * xyz / xyz.row(1).sum();
}

/// min ½xᵀQx s.t. Ax = b, x ≥ 0: primal–dual interior point, Mehrotra predictor–corrector.
VectorXd solve_qp(const MatrixXd& q, const MatrixXd& a, const VectorXd& b) {
  const int n = int(q.rows()), m = int(a.rows());
  VectorXd x = VectorXd::Constant(n, 1.0 / 3), z = VectorXd::Ones(n), y = VectorXd::Zero(m);
  for (int it = 0; it < 100; ++it) {
    VectorXd rd = q * x - a.transpose() * y - z, rp = a * x - b;
    double mu = x.dot(z) / n;
    std::fprintf(stderr, "  iteration %2d: mu %.2e, |Ax - b| %.2e, |dual residual| %.2e\n", it, mu, rp.norm(), rd.norm());
    if (mu < 1e-15 && rp.norm() < 1e-13 && rd.norm() < 1e-11) break;
    MatrixXd k = MatrixXd::Zero(n + m, n + m);
    k.topLeftCorner(n, n) = q;
    for (int i = 0; i < n; ++i) k(i, i) += z[i] / x[i];
    k.topRightCorner(n, m) = -a.transpose();
    k.bottomLeftCorner(m, n) = a;
    Eigen::PartialPivLU<MatrixXd> lu(k);
    // Newton step for the complementarity target Z·dx + X·dz = rc.
    auto step = [&](const VectorXd& rc, VectorXd& dx, VectorXd& dy, VectorXd& dz) {
      VectorXd r(n + m);
      r.head(n) = -rd + rc.cwiseQuotient(x);
      r.tail(m) = -rp;
      VectorXd s = lu.solve(r);
      dx = s.head(n);
      dy = s.tail(m);
      dz = (rc - z.cwiseProduct(dx)).cwiseQuotient(x);
    };
    auto max_step = [&](const VectorXd& v, const VectorXd& dv) {
      double t = 1;
      for (int i = 0; i < n; ++i)
        if (dv[i] < 0) t = std::min(t, -v[i] / dv[i]);
      return t;
    };
    VectorXd dx, dy, dz;
    step(-x.cwiseProduct(z), dx, dy, dz);  // predictor (affine scaling)
    double ap = max_step(x, dx), ad = max_step(z, dz);
    double mu_aff = (x + ap * dx).dot(z + ad * dz) / n, sigma = std::pow(mu_aff / mu, 3);
    step(-x.cwiseProduct(z) - dx.cwiseProduct(dz) + VectorXd::Constant(n, sigma * mu), dx, dy, dz);
    ap = std::min(1.0, 0.99 * max_step(x, dx));
    ad = std::min(1.0, 0.99 * max_step(z, dz));
    x += ap * dx;
    y += ad * dy;
    z += ad * dz;
  }
  return x;
}

}  // namespace

int main() {
  const MatrixXd w = colour_weights();
  const VectorXd white = w.rowwise().sum();
  std::fprintf(stderr, "white of the tables: %.7f %.7f %.7f\n", white[0], white[1], white[2]);

  // Unknowns: b_R at the nodes, then b_G, then b_B.
  const int n = 3 * kN, m = kN + 6;
  MatrixXd a = MatrixXd::Zero(m, n);
  VectorXd b = VectorXd::Zero(m);
  for (int i = 0; i < kN; ++i) {
    for (int k = 0; k < 3; ++k) a(i, k * kN + i) = 1;
    b[i] = 1;
  }
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j) {
      a.block(kN + 3 * k + j, k * kN, 1, kN) = w.row(j);
      b[kN + 3 * k + j] = j == k ? white[j] : 0.0;
    }
  MatrixXd q = MatrixXd::Zero(n, n);
  for (int k = 0; k < 3; ++k) {
    for (int i = 1; i + 1 < kN; ++i) {
      const int idx[3] = {i - 1, i, i + 1};
      const double c[3] = {1, -2, 1};
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) q(k * kN + idx[r], k * kN + idx[s]) += c[r] * c[s];
    }
    for (int i = 0; i + 1 < kN; ++i) {
      const int idx[2] = {i, i + 1};
      const double c[2] = {-1, 1};
      for (int r = 0; r < 2; ++r)
        for (int s = 0; s < 2; ++s) q(k * kN + idx[r], k * kN + idx[s]) += kEps * c[r] * c[s];
    }
  }
  VectorXd x = solve_qp(q, a, b).cwiseMax(0.0);

  // The interior point stops at ~1e-20 where a bound is active: those are zeros. Rounded to
  // float with b_B = 1 − b_R − b_G, so the partition holds to float rounding.
  float basis[kN][3];
  for (int i = 0; i < kN; ++i) {
    double r = x[i] < 1e-9 ? 0.0 : x[i], g = x[kN + i] < 1e-9 ? 0.0 : x[kN + i], bb = 1.0 - r - g;
    if (bb < 1e-9) {
      bb = 0;
      (r >= g ? r : g) = 1.0 - (r >= g ? g : r);
    }
    basis[i][0] = float(r);
    basis[i][1] = float(g);
    basis[i][2] = float(bb);
  }
  double worst_colour = 0, worst_sum = 0;
  for (int k = 0; k < 3; ++k) {
    VectorXd bk(kN);
    for (int i = 0; i < kN; ++i) bk[i] = basis[i][k];
    VectorXd rgb = w * bk;
    for (int j = 0; j < 3; ++j) worst_colour = std::max(worst_colour, std::abs(rgb[j] - (j == k ? white[j] : 0.0)));
    std::fprintf(stderr, "rgb_D65(b_%c) = %.8f %.8f %.8f\n", "RGB"[k], rgb[0], rgb[1], rgb[2]);
  }
  for (int i = 0; i < kN; ++i)
    worst_sum = std::max(worst_sum, std::abs(double(basis[i][0]) + basis[i][1] + basis[i][2] - 1.0));
  std::fprintf(stderr, "largest colour error %.2e, largest |sum - 1| %.2e\n", worst_colour, worst_sum);

  std::printf(
      "// GENERATED by tools/make_rgb_basis.cpp (build/bin/make_rgb_basis > brdf/rgb_basis_table.cpp): the\n"
      "// RGB -> spectrum basis of brdf/spectrum.h at 360, 365, ..., 830 nm, and the weights that give\n"
      "// the linear-sRGB colour under D65 (white-normalised) of a spectrum sampled there. How they are\n"
      "// computed: that program's header. Do not edit by hand.\n"
      "#include \"brdf/spectrum.h\"\n\nnamespace facet::rgb_basis_table {\n\n"
      "const float kBasis[kRgbNodes][3] = {\n");
  for (int i = 0; i < kN; ++i)
    std::printf("    {%.9g, %.9g, %.9g},  // %g nm\n", basis[i][0], basis[i][1], basis[i][2],
                cie::kLambdaMin + cie::kStep * i);
  std::printf("};\n\nconst float kColour[3][kRgbNodes] = {\n");
  for (int k = 0; k < 3; ++k) {
    std::printf("    {");
    for (int i = 0; i < kN; ++i) std::printf("%s%.9g,", i % 6 == 0 ? "\n        " : " ", w(k, i) / white[k]);
    std::printf("\n    },\n");
  }
  std::printf("};\n\n}  // namespace facet::rgb_basis_table\n");
  return 0;
}
