// The check every virtual acquisition's file must pass (brdf/rgl/acquisition.h): at the nodes
// the acquisition measured, the file reproduces the material it measured to float precision.
// Used by the acquisition's own tests (tests/brdf) and by `facet export`'s (tests/compress).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "brdf/angles.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/warp2d.h"
#include "brdf/spectrum.h"

namespace facet::test {

/// Largest relative difference between the file and the model at the nodes the acquisition
/// measured (incidence nodes with θi ≤ 75°, data nodes with cos θo ≥ 0.1), at the file's
/// bands (RGB: the channels against the colour of the model's spectrum, rgb_from_spectrum).
/// mirror_x/y evaluate the mirrored configuration instead (reductions).
inline double node_error(const RglBrdf& b, const Brdf& model, const RglTables& t, bool mirror_x = false,
                  bool mirror_y = false) {
  Warp2D<2> vndf(t.vndf_w, t.vndf_h, t.vndf, {t.phi_i, t.theta_i}, Warp2D<2>::Kind::Distribution);
  std::vector<float> lambda = t.wavelengths, spectrum_lambda;
  if (t.rgb) {
    lambda = {kRgbNominal[0], kRgbNominal[1], kRgbNominal[2]};
    for (int i = 0; i < kRgbNodes; ++i) spectrum_lambda.push_back(rgb_node_lambda(i));
  }
  std::vector<float> a(lambda.size()), r(lambda.size()), spectrum(spectrum_lambda.size());
  double worst = 0;
  int checked = 0;
  for (size_t ia = 0; ia < t.n_phi(); ++ia)
    for (float theta : t.theta_i) {
      // With reduction 2 the two ends of the φi range are the same directions rotated by π:
      // the reader maps one onto the other, whose data nodes lie elsewhere. Skip them.
      if (t.reduction() == 2 && (ia == 0 || ia + 1 == t.n_phi())) continue;
      float phi = t.phi_i[ia];
      if (theta > 75.f * kPi / 180.f) continue;
      Vec3 wi = spherical_direction(theta, phi);
      float param[2] = {phi, theta};
      for (uint32_t y = 0; y < t.n; ++y)
        for (uint32_t x = 0; x < t.n; ++x) {
          Vec2 u = vndf.sample({float(x) / (t.n - 1), float(y) / (t.n - 1)}, param).first;
          Vec3 h = spherical_direction(rgl_u_to_theta(u.x),
                                       rgl_u_to_phi(u.y) + (t.isotropic() ? phi : 0.f));
          Vec3 wo = normalize(reflect(wi, h));
          if (wo.z < 0.1f) continue;
          Vec3 wi2 = wi;
          if (mirror_x) wi2.x = -wi2.x, wo.x = -wo.x;
          if (mirror_y) wi2.y = -wi2.y, wo.y = -wo.y;
          if (t.rgb) {
            b.eval_bands(wi2, wo, a);
            model.eval(wi2, wo, spectrum_lambda, spectrum);
            rgb_from_spectrum(spectrum, r.data());
          } else {
            b.eval(wi2, wo, lambda, a);
            model.eval(wi2, wo, lambda, r);
          }
          for (size_t k = 0; k < lambda.size(); ++k)
            worst = std::max(worst, std::abs(double(a[k]) - r[k]) / r[k]);
          ++checked;
        }
    }
  REQUIRE(checked > 50);
  return worst;
}

}  // namespace facet::test
