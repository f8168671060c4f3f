// Wavefront OBJ loading through tinyobjloader (see mesh.h): every object and group of the file
// in one mesh, faces triangulated, (position, normal, uv) corners de-duplicated into vertices.
#include <tiny_obj_loader.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include "brdf/util/error.h"
#include "renderer/geometry/mesh.h"

namespace facet::render {

TriangleMesh load_obj(const std::string& path, const Transform& transform, bool smooth) {
  if (!std::filesystem::is_regular_file(path)) fail("mesh file not found: ", path);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, cfg))
    fail("cannot read OBJ file ", path, ": ", reader.Error().empty() ? "parse error" : reader.Error());
  const auto& attrib = reader.GetAttrib();
  TriangleMesh m;
  std::map<std::tuple<int, int, int>, uint32_t> corner_to_vertex;
  bool any_normal = false, all_normals = true, all_uvs = true;
  for (const auto& shape : reader.GetShapes())
    for (const auto& idx : shape.mesh.indices) {
      any_normal |= idx.normal_index >= 0;
      all_normals &= idx.normal_index >= 0;
      all_uvs &= idx.texcoord_index >= 0;
    }
  bool use_normals = any_normal && all_normals, use_uvs = all_uvs;
  size_t nv = attrib.vertices.size() / 3;
  for (const auto& shape : reader.GetShapes()) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      int fv = shape.mesh.num_face_vertices[f];
      if (fv != 3) fail("OBJ file ", path, ": face ", f, " of '", shape.name, "' has ", fv, " vertices after triangulation");
      for (int k = 0; k < 3; ++k) {
        const auto& idx = shape.mesh.indices[offset + k];
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
          fail("OBJ file ", path, ": vertex index out of range in '", shape.name, "'");
        auto key = std::make_tuple(idx.vertex_index, use_normals ? idx.normal_index : -1,
                                   use_uvs ? idx.texcoord_index : -1);
        auto it = corner_to_vertex.find(key);
        if (it == corner_to_vertex.end()) {
          uint32_t id = uint32_t(m.positions.size());
          const float* p = &attrib.vertices[3 * idx.vertex_index];
          Vec3 pos{p[0], p[1], p[2]};
          if (!std::isfinite(pos.x) || !std::isfinite(pos.y) || !std::isfinite(pos.z))
            fail("OBJ file ", path, ": vertex ", idx.vertex_index, " is not finite");
          m.positions.push_back(pos);
          if (use_normals) {
            const float* n = &attrib.normals[3 * idx.normal_index];
            m.normals.push_back(normalize(Vec3{n[0], n[1], n[2]}));
          }
          if (use_uvs) {
            const float* t = &attrib.texcoords[2 * idx.texcoord_index];
            m.uvs.push_back({t[0], t[1]});
          }
          it = corner_to_vertex.emplace(key, id).first;
        }
        m.indices.push_back(it->second);
      }
      offset += 3;
    }
  }
  if (m.indices.empty()) fail("OBJ file ", path, " holds no triangles");
  if (m.normals.empty() && smooth) m.compute_smooth_normals();
  m.apply(transform);
  return m;
}

}  // namespace facet::render
