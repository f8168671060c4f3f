// Direct light from a small area light, against an independent quadrature: a diffuse plane
// lit by a disk emitter facing it, seen from above, every pixel's radiance ρ/π · E(p) with
// E(p) = ∫_disk L cos θp cos θl / d² dA. Near the light and far from it — where a shadow ray
// nearly parallel to the light's plane once overshot it by the surface offset and hit the
// light itself, so that the ground beyond a line went black (issue 12). NEE and BSDF-sampled
// hits of the light are combined by MIS, so the check also fails if their weights do not sum
// to one. Tolerance per pixel: a Z-test on the render's own luminance variance, Šidák-
// corrected over the pixels at an overall level of 1e-3, plus the pixel-footprint averaging
// of E (its relative curvature over a pixel, ≤ 1e-3 here, bounded by 2e-3).
#include <catch2/catch.hpp>

#include <cmath>

#include "render_test_util.h"
#include "renderer/film/camera.h"
#include "renderer/spectrum/color.h"

using namespace facet;
using namespace facet::render;

namespace {

// Irradiance at (x, 0, z) on the plane y = 0 from a disk of radius r at height h, facing down,
// of constant radiance L: midpoint quadrature in polar coordinates over the disk.
double disk_irradiance(double x, double z, double h, double r, double L) {
  const int nr = 200, na = 400;
  double e = 0;
  for (int i = 0; i < nr; ++i) {
    const double rho = (i + 0.5) / nr * r;
    for (int j = 0; j < na; ++j) {
      const double a = (j + 0.5) / na * 2 * kPiD;
      const double dx = rho * std::cos(a) - x, dz = rho * std::sin(a) - z;
      const double d2 = dx * dx + dz * dz + h * h;
      e += L * (h * h / d2) / d2 * rho;  // cos θp = cos θl = h / d
    }
  }
  return e * (r / nr) * (2 * kPiD / na);
}

double constant_luminance(double v) {
  auto xyz = spectrum_to_xyz([v](float) { return float(v); });
  Rgb c = xyz_to_linear_srgb(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  return luminance_of(c);
}

}  // namespace

TEST_CASE("a plane lit by a small disk light: radiance against a quadrature, near the light and far from it") {
  const double h = 1.0, r = 0.1, L = 20.0, rho = 0.5;
  std::string dir = test::scratch_dir("area_light");
  std::string path = test::write_scene(dir, "disk.json", R"({
    "camera": {"position": [0, 6, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "fov": 60},
    "film": {"width": 48, "height": 48, "lambda_min": 400, "lambda_max": 700},
    "integrator": {"spp": 64, "max_depth": 4, "seed": 9},
    "materials": {"ground": {"type": "diffuse", "reflectance": 0.5}},
    "shapes": [{"type": "rectangle", "center": [0, 0, 0], "u": [8, 0, 0], "v": [0, 0, -8], "material": "ground"},
               {"type": "disk", "center": [0, 1, 0], "normal": [0, -1, 0], "radius": 0.1, "emission": 20}]
  })");
  Scene s = load_scene(path);
  int ground = -1;
  for (size_t i = 0; i < s.materials.size(); ++i)
    if (s.materials[i].name == "ground") ground = int(i);
  REQUIRE(ground >= 0);
  RenderOptions o = test::quiet();
  o.mask_materials = {ground};
  RenderResult img = render::render(s, o);

  PinholeCamera cam(s.camera, img.image.width, img.image.height);
  const int w = img.image.width, hgt = img.image.height;
  // Pixels wholly on the ground (not the disk's silhouette), tested one by one.
  size_t n = 0;
  for (size_t p = 0; p < img.mask.pixel_count(); ++p) n += img.mask.pixels[p] >= 1.f;
  REQUIRE(n > 2000);
  const double zmax = test::normal_two_sided_quantile(test::sidak(1e-3, double(n)));
  double worst = 0, far_sum = 0, far_expected = 0;
  int worst_x = -1, worst_y = -1;
  for (int y = 0; y < hgt; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      if (img.mask.pixels[p] < 1.f) continue;
      Vec3 d = cam.direction(x + 0.5f, y + 0.5f), c = cam.origin();
      const double t = -c.y / d.y;
      const double px = c.x + t * d.x, pz = c.z + t * d.z;
      const double expected = constant_luminance(rho / kPiD * disk_irradiance(px, pz, h, r, L));
      const double got = luminance(&img.image.pixels[3 * p]);
      const double sigma = std::sqrt(img.luminance_variance.pixels[p] / img.spp);
      const double z = std::abs(got - expected) / (sigma + 2e-3 * expected);
      if (z > worst) worst = z, worst_x = x, worst_y = y;
      if (px * px + pz * pz > 2.5 * 2.5) far_sum += got, far_expected += expected;  // > 2.5 h from the axis
    }
  INFO("worst |Z| " << worst << " (threshold " << zmax << ") at pixel (" << worst_x << ", " << worst_y << ")");
  CHECK(worst <= zmax);
  // The far ground is lit (it was black), to 2 % in sum.
  REQUIRE(far_expected > 0);
  CHECK(far_sum == Approx(far_expected).epsilon(0.02));
}
