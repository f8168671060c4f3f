// Wavefront OBJ loading through tinyobjloader (see mesh.h): every object and group of the file
// in one mesh, faces triangulated, (position, normal, uv) corners de-duplicated into vertices.
//
// Before tinyobjloader sees the text, every face index is checked here, with the line it is
// on: tinyobjloader parses indices without an overflow check and, when it triangulates a
// polygon, reads positions through them unchecked. An index must be a non-zero integer that
// fits in int; a positive one at most the file's count of its kind (v, vt, vn), a negative
// (relative) one at most the count before its line. The values the mesh uses must be finite,
// and normals non-zero. Material libraries (mtllib) are not read: facet's materials come from
// the scene file.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cstdlib>
#include <string_view>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <tuple>

#include "brdf/util/error.h"
#include "renderer/geometry/mesh.h"

namespace facet::render {

namespace {

bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Line numbers (1-based) of every v, vt and vn statement, in order.
struct ObjLines {
  std::vector<uint32_t> v, vt, vn;
};

const char* const kKindName[3] = {"vertex", "texture-coordinate", "normal"};
const char* const kKindPlural[3] = {"vertices", "texture coordinates", "normals"};
const char* const kKindSingular[3] = {"vertex", "texture coordinate", "normal"};
std::string count_of(size_t n, int kind) { return str(n, " ", n == 1 ? kKindSingular[kind] : kKindPlural[kind]); }

// One index of a face corner ("12", "-3"): the text from p to end, which is not empty.
void check_index(const std::string& path, uint32_t line, int kind, const char* p, const char* end,
                 size_t total, size_t before) {
  auto where = [&] { return str("OBJ file ", path, " line ", line, ": "); };
  bool neg = *p == '-';
  if (*p == '+' || *p == '-') ++p;
  if (p == end) fail(where(), "empty ", kKindName[kind], " index");
  long long v = 0;
  for (; p != end; ++p) {
    if (*p < '0' || *p > '9') fail(where(), kKindName[kind], " index is not an integer");
    v = v * 10 + (*p - '0');
    if (v > INT_MAX) fail(where(), kKindName[kind], " index is too large (at most ", INT_MAX, ")");
  }
  if (v == 0) fail(where(), kKindName[kind], " index 0 (OBJ indices start at 1; negative ones count back)");
  if (!neg && size_t(v) > total)
    fail(where(), kKindName[kind], " index ", v, " is out of range: the file has ", count_of(total, kind));
  if (neg && size_t(v) > before)
    fail(where(), kKindName[kind], " index -", v, " is out of range: only ", count_of(before, kind),
         " come before this line");
}

// The numbers of a v, vt or vn statement (text [p, eol)): each a finite number within float's
// range (tinyobjloader reads "nan" or "1.5x" as 0 or 1.5 without a word), and enough of them.
void check_numbers(const std::string& path, uint32_t line, std::string_view word, const std::string& text,
                   size_t p, size_t eol) {
  const int need = word == "vt" ? 1 : 3;
  int count = 0;
  while (p < eol) {
    while (p < eol && space(text[p])) ++p;
    size_t q = p;
    while (q < eol && !space(text[q])) ++q;
    if (p == q || text[p] == '#') break;
    std::string token(text, p, q - p);
    char* end = nullptr;
    double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(v) || std::fabs(v) > FLT_MAX)
      fail("OBJ file ", path, " line ", line, ": '", token, "' in a ", word,
           " statement is not a finite number within float's range");
    ++count;
    p = q;
  }
  if (count < need)
    fail("OBJ file ", path, " line ", line, ": a ", word, " statement needs at least ", need, " numbers, got ", count);
}

// Count v/vt/vn statements, then check every index of every face ("f" lines).
ObjLines check_obj_text(const std::string& path, const std::string& text) {
  ObjLines lines;
  struct Line {
    uint32_t number;
    size_t begin, end;
    size_t counts[3];  // v, vt, vn before this line
  };
  std::vector<Line> faces;
  uint32_t number = 0;
  for (size_t pos = 0; pos < text.size();) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++number;
    if (number == UINT32_MAX) fail("OBJ file ", path, ": too many lines");
    size_t p = pos;
    while (p < eol && space(text[p])) ++p;
    size_t q = p;
    while (q < eol && !space(text[q])) ++q;
    std::string_view word(text.data() + p, q - p);
    if (word == "v" || word == "vt" || word == "vn") {
      check_numbers(path, number, word, text, q, eol);
      (word == "v" ? lines.v : word == "vt" ? lines.vt : lines.vn).push_back(number);
    } else if (word == "f") faces.push_back({number, q, eol, {lines.v.size(), lines.vt.size(), lines.vn.size()}});
    pos = eol + 1;
  }
  const size_t total[3] = {lines.v.size(), lines.vt.size(), lines.vn.size()};
  for (const Line& f : faces) {
    size_t p = f.begin;
    while (p < f.end) {
      while (p < f.end && space(text[p])) ++p;
      size_t q = p;
      while (q < f.end && !space(text[q])) ++q;
      if (p == q || text[p] == '#') break;  // the end of the line, or a comment
      // v, v/vt, v//vn or v/vt/vn
      int kind = 0;
      size_t a = p;
      for (size_t k = p; k <= q; ++k) {
        if (k < q && text[k] != '/') continue;
        if (kind > 2)
          fail("OBJ file ", path, " line ", f.number, ": a face corner has more than three indices (v/vt/vn)");
        if (k > a) check_index(path, f.number, kind, text.data() + a, text.data() + k, total[kind], f.counts[kind]);
        else if (kind == 0) fail("OBJ file ", path, " line ", f.number, ": a face corner without a vertex index");
        ++kind;
        a = k + 1;
      }
      p = q;
    }
  }
  return lines;
}

bool finite(const float* p, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(p[k])) return false;
  return true;
}

}  // namespace

TriangleMesh load_obj(const std::string& path, const Transform& transform, bool smooth) {
  if (!std::filesystem::is_regular_file(path)) fail("mesh file not found: ", path);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open OBJ file ", path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const ObjLines lines = check_obj_text(path, text);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", cfg))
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
  const size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3, nt = attrib.texcoords.size() / 2;
  // The line of the n-th statement of a kind, for messages ("line 12"); 0 if unknown.
  auto line_of = [](const std::vector<uint32_t>& l, size_t i) { return i < l.size() ? l[i] : 0u; };
  for (const auto& shape : reader.GetShapes()) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      int fv = shape.mesh.num_face_vertices[f];
      if (fv != 3) fail("OBJ file ", path, ": face ", f, " of '", shape.name, "' has ", fv, " vertices after triangulation");
      for (int k = 0; k < 3; ++k) {
        const auto& idx = shape.mesh.indices[offset + k];
        // Checked above already; kept so that no index is ever used unchecked.
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
          fail("OBJ file ", path, ": vertex index out of range in '", shape.name, "'");
        if (use_normals && size_t(idx.normal_index) >= nn)
          fail("OBJ file ", path, ": normal index out of range in '", shape.name, "'");
        if (use_uvs && size_t(idx.texcoord_index) >= nt)
          fail("OBJ file ", path, ": texture-coordinate index out of range in '", shape.name, "'");
        auto key = std::make_tuple(idx.vertex_index, use_normals ? idx.normal_index : -1,
                                   use_uvs ? idx.texcoord_index : -1);
        auto it = corner_to_vertex.find(key);
        if (it == corner_to_vertex.end()) {
          uint32_t id = uint32_t(m.positions.size());
          const float* p = &attrib.vertices[3 * size_t(idx.vertex_index)];
          if (!finite(p, 3))
            fail("OBJ file ", path, " line ", line_of(lines.v, idx.vertex_index), ": vertex ", idx.vertex_index + 1,
                 " is not finite (", p[0], " ", p[1], " ", p[2], ")");
          m.positions.push_back({p[0], p[1], p[2]});
          if (use_normals) {
            const float* n = &attrib.normals[3 * size_t(idx.normal_index)];
            // Scaled by its largest component first, so that a huge but finite normal is a direction.
            float big = std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])});
            Vec3 nrm = Vec3{n[0], n[1], n[2]} / (big > 0 && std::isfinite(big) ? big : 1.f);
            if (!finite(n, 3) || !(length(nrm) > 0))
              fail("OBJ file ", path, " line ", line_of(lines.vn, idx.normal_index), ": normal ",
                   idx.normal_index + 1, " (", n[0], " ", n[1], " ", n[2], ") is not a finite non-zero vector");
            m.normals.push_back(normalize(nrm));
          }
          if (use_uvs) {
            const float* t = &attrib.texcoords[2 * size_t(idx.texcoord_index)];
            if (!finite(t, 2))
              fail("OBJ file ", path, " line ", line_of(lines.vt, idx.texcoord_index), ": texture coordinate ",
                   idx.texcoord_index + 1, " is not finite (", t[0], " ", t[1], ")");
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
