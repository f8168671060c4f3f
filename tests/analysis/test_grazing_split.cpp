// The report's near-grazing split (analysis/compare/image_compare.h: grazing_from_cosines):
// one definition, view or light cosine below cos 80°, on hand-made cosine images and on a real
// render where part of the object sees no light sample.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "analysis/compare/image_compare.h"
#include "brdf/vec.h"
#include "renderer/render_test_util.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::render;
using namespace facet::analysis;

TEST_CASE("grazing split: one definition, view or light cosine below cos 80°, no light sample judged by view") {
  // The report's split (grazing_from_cosines on a render's cos_view and cos_light images).
  RenderResult r;
  r.cos_view = Image(5, 1, 1);
  r.cos_light = Image(5, 1, 1);
  // pixel:   facing, grazing view, grazing light, no light sample (cos_light 0), no light + grazing view
  float cv[5] = {0.9f, 0.1f, 0.9f, 0.9f, 0.1f}, cl[5] = {0.8f, 0.8f, 0.05f, 0.f, 0.f};
  for (int i = 0; i < 5; ++i) {
    r.cos_view.pixels[i] = cv[i];
    r.cos_light.pixels[i] = cl[i];
  }
  CHECK(grazing_from_cosines(r.cos_view, r.cos_light) == std::vector<uint8_t>{0, 1, 1, 0, 1});
  CHECK(grazing_from_cosines(r.cos_view, r.cos_light, "c", std::cos(89.0 * kPi / 180)) ==
        std::vector<uint8_t>{0, 0, 0, 0, 0});
  // The same through the image `facet compare --cosines` reads (view in R, light in G).
  Image c(5, 1, 3);
  for (int i = 0; i < 5; ++i) {
    c.pixels[3 * i] = cv[i];
    c.pixels[3 * i + 1] = cl[i];
  }
  CHECK(grazing_from_cosine_image(c, "c.exr") == std::vector<uint8_t>{0, 1, 1, 0, 1});
}

TEST_CASE("grazing split of a real render: a pixel lit by no light sample is not grazing by light") {
  // A sphere facing the camera under a single small overhead light: the lower half of the
  // sphere sees no light above its horizon (cos_light = 0), and only its view decides.
  std::string dir = test::scratch_dir("grazing_no_light");
  std::ofstream(dir + "/s.json") << R"({
    "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 30},
    "film": {"width": 16, "height": 16},
    "integrator": {"spp": 4, "max_depth": 1},
    "materials": {"m": {"type": "diffuse", "reflectance": 0.5}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m"},
               {"type": "disk", "center": [0, 5, 0], "normal": [0, -1, 0], "radius": 0.2, "emission": 10}]})";
  Scene s = load_scene(dir + "/s.json");
  RenderOptions o;
  o.progress = false;
  RenderResult r = facet::render::render(s, o);
  std::vector<uint8_t> g = grazing_from_cosines(r.cos_view, r.cos_light);
  int unlit_facing = 0;
  for (size_t p = 0; p < g.size(); ++p)
    if (r.mask.pixels[p] > 0.5f && r.cos_light.pixels[p] == 0.f && r.cos_view.pixels[p] > 0.5f) {
      ++unlit_facing;
      CHECK(g[p] == 0);
    }
  CHECK(unlit_facing > 0);
}
