// A procedural photo-studio environment, rasterised into a lat-long map so that it is
// importance-sampled like any other: a dim vertical gradient (darker below the horizon), a
// large soft overhead key light tilted towards the camera side (+z), and two tall rim
// softboxes behind the subject on the left and right. Neutral (D65) light. `scale` multiplies
// everything; the map is rotated with the environment's rotation.
#pragma once

#include "renderer/image/image.h"

namespace facet::render {

struct StudioOptions {
  int width = 512, height = 256;
  float key = 8.f;       ///< radiance of the overhead key softbox
  float rim = 4.f;       ///< radiance of each rim softbox
  float ambient = 0.15f; ///< radiance of the gradient at the zenith (half of it at the horizon)
};

Image make_studio_map(const StudioOptions& options = {});

}  // namespace facet::render
