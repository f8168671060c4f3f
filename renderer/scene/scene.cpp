// Scene helpers (see scene.h).
#include "renderer/scene/scene.h"

#include <algorithm>

namespace facet::render {

std::vector<std::string> Scene::measured_files() const {
  std::vector<std::string> out;
  for (const auto& m : materials)
    if ((m.kind == MaterialKind::Measured || m.kind == MaterialKind::Compressed) &&
        std::find(out.begin(), out.end(), m.file) == out.end())
      out.push_back(m.file);
  return out;
}

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const auto& s : shapes) n += s.mesh.triangle_count();
  return n;
}

}  // namespace facet::render
