// Scene files → Scene (see scene_loader.h; the format is documented in scenes/README.md).
#include "renderer/scene/scene_loader.h"

#include <filesystem>
#include <iterator>
#include <cstdio>
#include <fstream>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "brdf/util/error.h"
#include "brdf/util/memory.h"
#include "renderer/film/spectral_film.h"
#include "compress/fbrdf_file.h"
#include "renderer/geometry/subdivide.h"
#include "renderer/image/render_files.h"
#include "renderer/lights/studio.h"
#include "renderer/scene/json_util.h"
#include "renderer/scene/material_loader.h"
#include "renderer/scene/spectrum_json.h"

namespace facet::render {

using namespace json_util;
namespace fs = std::filesystem;

namespace {

// The parsed scene file and, if asked, the FNV-1a hash of its bytes (hex).
json read_json(const std::string& path, std::string* hash = nullptr) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open scene file ", path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (hash) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)compress::fnv1a64(text.data(), text.size()));
    *hash = hex;
  }
  return parse_json(text, path);
}

// Stated ranges (scenes/README.md "Numbers"); positions and lengths: ±kMaxCoordinate.
constexpr float kMinScale = 1e-6f, kMaxScale = 1e6f;  // |scale factor|
constexpr float kMaxDegrees = 36000.f;                // |rotation angle|
constexpr float kMaxEnvScale = 1e6f, kMaxExposure = 64.f;

Transform parse_transform(const json& j, const Where& w) {
  check_keys(j, w, {"scale", "rotate", "translate"});
  Transform t;
  if (has(j, "scale")) {
    const json& s = j.at("scale");
    Vec3 v = s.is_number() ? Vec3{1, 1, 1} * to_float(s, w["scale"], -kMaxScale, kMaxScale)
                           : as_vec3(s, w["scale"], kMaxScale);
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(v[k]) >= kMinScale))
        fail_at(s.is_number() ? w["scale"] : w["scale"][size_t(k)],
                str("scale factors must be non-zero, at least ", kMinScale, " in magnitude, got ",
                    (s.is_number() ? s : s[k]).dump()));
    t = Transform::scale(v);
  }
  if (has(j, "rotate")) {
    const json& r = j.at("rotate");
    auto one = [&](const json& a, const Where& wa) {
      if (!a.is_array() || a.size() != 4)
        fail_at(wa, "expected [axis_x, axis_y, axis_z, degrees] or a list of them");
      Vec3 axis{to_float(a[0], wa[0], -kMaxCoordinate, kMaxCoordinate), to_float(a[1], wa[1], -kMaxCoordinate, kMaxCoordinate),
                to_float(a[2], wa[2], -kMaxCoordinate, kMaxCoordinate)};
      if (!(length(axis) > 0)) fail_at(wa, "rotation axis must be non-zero");
      t = Transform::rotate(axis, to_float(a[3], wa[3], -kMaxDegrees, kMaxDegrees)) * t;
    };
    if (r.is_array() && !r.empty() && r[0].is_array()) {
      for (size_t i = 0; i < r.size(); ++i) one(r[i], w["rotate"][i]);
    } else {
      one(r, w["rotate"]);
    }
  }
  if (has(j, "translate")) t = Transform::translate(as_vec3(j.at("translate"), w["translate"])) * t;
  return t;
}

// After its transform, every vertex of a shape must be finite and within ±kMaxCoordinate, and
// every normal finite: a scale times a large mesh can leave float's range. `label` names the
// shape ("obj mesh.obj", "sphere").
void check_mesh(const TriangleMesh& m, const Where& w, const std::string& label) {
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3& p = m.positions[i];
    for (int k = 0; k < 3; ++k)
      if (!(std::fabs(p[k]) <= kMaxCoordinate))
        fail_at(w, str("vertex ", i, " of the ", label, " is at (", p.x, ", ", p.y, ", ", p.z, ") after the transform, outside ±",
                       kMaxCoordinate, " (the largest coordinate a scene may use)"));
  }
  for (size_t i = 0; i < m.normals.size(); ++i) {
    const Vec3& n = m.normals[i];
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
      fail_at(w, str("normal ", i, " of the ", label, " is not finite after the transform"));
  }
}

TangentSpec parse_tangent(const json& obj, const Where& w) {
  TangentSpec t;
  if (!has(obj, "tangent")) return t;
  const json& j = obj.at("tangent");
  if (j.is_string()) {
    if (j.get<std::string>() != "uv")
      fail_at(w["tangent"], "expected \"uv\", a direction [x, y, z] or {\"around\": [x, y, z]}");
    t.kind = TangentSpec::Kind::Uv;
  } else if (j.is_object()) {
    check_keys(j, w["tangent"], {"around"});
    t.kind = TangentSpec::Kind::Around;
    t.vector = normalize(require_vec3(j, w["tangent"], "around"));
    if (!(length(t.vector) > 0)) fail_at(w["tangent"]["around"], "must be non-zero");
  } else {
    t.kind = TangentSpec::Kind::Vector;
    t.vector = as_vec3(j, w["tangent"]);
    if (!(length(t.vector) > 0)) fail_at(w["tangent"], "must be non-zero");
  }
  return t;
}

TriangleMesh parse_geometry(const json& s, const Where& w, const std::string& base_dir, std::string* label) {
  std::string type = require_string(s, w, "type");
  static const std::initializer_list<const char*> common = {"type", "material", "transform", "tangent",
                                                            "emission", "two_sided_emission", "flip_normals"};
  auto keys = [&](std::initializer_list<const char*> extra) {
    std::vector<const char*> all(common);
    all.insert(all.end(), extra);
    for (auto it = s.begin(); it != s.end(); ++it) {
      bool ok = false;
      for (const char* a : all) ok |= it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : all) list += std::string(list.empty() ? "" : ", ") + a;
        fail_at(w[it.key()], "unknown key for a " + type + "; expected one of: " + list);
      }
    }
  };
  Transform xf = has(s, "transform") ? parse_transform(s.at("transform"), w["transform"]) : Transform{};
  TriangleMesh mesh;
  if (type == "obj") {
    keys({"file", "smooth", "subdivide"});
    std::string file = resolve_path(base_dir, require_string(s, w, "file"));
    if (!fs::is_regular_file(file)) fail_at(w["file"], "mesh file not found: " + file);
    bool smooth = get_bool(s, w, "smooth", true);
    int levels = get_int(s, w, "subdivide", 0, 0, 8);
    try {
      mesh = load_obj(file, xf, smooth);
    } catch (const Error& e) {
      fail_at(w["file"], e.what());
    }
    // Each level quadruples the triangles: refuse what would not fit in memory.
    if (double(mesh.triangle_count()) * std::pow(4.0, levels) > 5e7)
      fail_at(w["subdivide"], str(levels, " levels of ", mesh.triangle_count(), " triangles would make ",
                                  double(mesh.triangle_count()) * std::pow(4.0, levels),
                                  " (at most 50 million triangles)"));
    if (levels > 0) mesh = loop_subdivide(mesh, levels, smooth);
    *label = "obj " + s.at("file").get<std::string>();
    return mesh;
  }
  if (type == "sphere") {
    keys({"center", "radius"});
    float r = require_float(s, w, "radius", 0.f, kMaxCoordinate);
    if (!(r > 0)) fail_at(w["radius"], "must be > 0");
    mesh = make_sphere(get_vec3(s, w, "center", {}), r);
  } else if (type == "rectangle") {
    keys({"center", "u", "v"});
    Vec3 u = require_vec3(s, w, "u"), v = require_vec3(s, w, "v");
    if (!(length(cross(u, v)) > 0)) fail_at(w, "'u' and 'v' must be non-zero and not parallel");
    mesh = make_rectangle(get_vec3(s, w, "center", {}), u, v);
  } else if (type == "disk") {
    keys({"center", "normal", "radius"});
    float r = require_float(s, w, "radius", 0.f, kMaxCoordinate);
    if (!(r > 0)) fail_at(w["radius"], "must be > 0");
    Vec3 n = get_vec3(s, w, "normal", {0, 1, 0});
    if (!(length(n) > 0)) fail_at(w["normal"], "must be non-zero");
    mesh = make_disk(get_vec3(s, w, "center", {}), n, r);
  } else {
    fail_at(w["type"], "unknown shape type '" + type + "'; expected obj, sphere, rectangle or disk");
  }
  mesh.apply(xf);
  *label = type;
  return mesh;
}

std::unique_ptr<Environment> parse_environment(const json& j, const Where& w, const std::string& base_dir) {
  std::string type = require_string(j, w, "type");
  if (type == "constant") {
    check_keys(j, w, {"type", "radiance"});
    return std::make_unique<ConstantEnvironment>(parse_spectrum(require(j, w, "radiance"), w["radiance"], SpectrumUse::Emission));
  }
  if (type == "studio") {
    check_keys(j, w, {"type", "scale", "rotate", "key", "rim", "ambient"});
    StudioOptions so;
    so.key = get_float(j, w, "key", so.key, 0.f, kMaxEnvScale);
    so.rim = get_float(j, w, "rim", so.rim, 0.f, kMaxEnvScale);
    so.ambient = get_float(j, w, "ambient", so.ambient, 0.f, kMaxEnvScale);
    return std::make_unique<LatLongEnvironment>(make_studio_map(so), get_float(j, w, "scale", 1.f, 0.f, kMaxEnvScale),
                                                get_float(j, w, "rotate", 0.f, -kMaxDegrees, kMaxDegrees),
                                                w.file + " (studio)");
  }
  if (type == "latlong") {
    check_keys(j, w, {"type", "file", "scale", "rotate"});
    std::string file = resolve_path(base_dir, require_string(j, w, "file"));
    if (!fs::is_regular_file(file)) fail_at(w["file"], "environment map not found: " + file);
    float scale = get_float(j, w, "scale", 1.f, 0.f, kMaxEnvScale);
    float rotate = get_float(j, w, "rotate", 0.f, -kMaxDegrees, kMaxDegrees);
    try {
      return load_latlong_environment(file, scale, rotate);
    } catch (const Error& e) {
      fail_at(w["file"], e.what());
    }
  }
  fail_at(w["type"], "unknown environment type '" + type + "'; expected constant, studio or latlong");
}

// The materials the shapes reference, in the order of first use, checked to exist.
std::vector<std::string> referenced_materials(const json& root, const Where& w) {
  std::vector<std::string> names;
  const json& shapes = require(root, w, "shapes");
  if (!shapes.is_array()) fail_at(w["shapes"], "expected an array, got " + type_name(shapes));
  const json* mats = has(root, "materials") ? &root.at("materials") : nullptr;
  if (mats && !mats->is_object()) fail_at(w["materials"], "expected an object of named materials");
  for (size_t i = 0; i < shapes.size(); ++i) {
    const json& s = shapes[i];
    if (!s.is_object()) fail_at(w["shapes"][i], "expected an object, got " + type_name(s));
    if (!has(s, "material")) {
      if (!has(s, "emission")) fail_at(w["shapes"][i]["material"], "missing (only emitters may omit it)");
      continue;
    }
    std::string name = require_string(s, w["shapes"][i], "material");
    if (!mats || !mats->contains(name)) fail_at(w["shapes"][i]["material"], "unknown material '" + name + "'");
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

}  // namespace

std::vector<std::string> list_measured_materials(const std::string& path_in) {
  std::string path = fs::absolute(path_in).lexically_normal().string();
  json root = read_json(path);
  Where w{path, ""};
  std::string base = fs::path(path).parent_path().string();
  std::vector<std::string> out;
  for (const auto& name : referenced_materials(root, w)) {
    auto file = measured_material_file(root["materials"][name], w["materials"][name], base);
    if (file && std::find(out.begin(), out.end(), *file) == out.end()) out.push_back(*file);
  }
  return out;
}

Scene load_scene(const std::string& path_in, const SceneOptions& options) {
  if (!fs::is_regular_file(path_in)) fail("scene file not found: ", path_in);
  std::string path = fs::absolute(path_in).lexically_normal().string();
  Scene scene;
  json root = read_json(path, &scene.file_hash);
  Where w{path, ""};
  check_keys(root, w, {"camera", "film", "integrator", "materials", "shapes", "environment", "description"});
  std::string base = fs::path(path).parent_path().string();
  scene.path = path;

  // 1. Everything is checked before any material is loaded (a measured material in compressed
  // mode is a fit, which can take minutes): camera, film, integrator, output, shapes, lights,
  // environment and every referenced material's keys and files.
  if (has(root, "camera")) {
    const json& c = root["camera"];
    Where wc = w["camera"];
    check_keys(c, wc, {"position", "look_at", "up", "fov"});
    scene.camera.position = get_vec3(c, wc, "position", scene.camera.position);
    scene.camera.look_at = get_vec3(c, wc, "look_at", scene.camera.look_at);
    scene.camera.up = get_vec3(c, wc, "up", scene.camera.up);
    scene.camera.fov_deg = get_float(c, wc, "fov", scene.camera.fov_deg);
    if (!(scene.camera.fov_deg > 0 && scene.camera.fov_deg < 180)) fail_at(wc["fov"], "must be in (0, 180) degrees");
    Vec3 d = scene.camera.look_at - scene.camera.position;
    if (!(length(d) > 0) || !(length(cross(normalize(d), normalize(scene.camera.up))) > 1e-6f))
      fail_at(wc, "'look_at' must differ from 'position' and not lie along 'up'");
  }
  std::string output = fs::path(path).stem().string();
  if (has(root, "film")) {
    const json& f = root["film"];
    Where wf = w["film"];
    check_keys(f, wf, {"width", "height", "output", "lambda_min", "lambda_max", "exposure"});
    scene.film.width = get_int(f, wf, "width", scene.film.width, 1, 16384);
    scene.film.height = get_int(f, wf, "height", scene.film.height, 1, 16384);
    if (has(f, "output")) {
      std::string o = get_string(f, wf, "output", "");
      if (o.empty()) fail_at(wf["output"], "must not be empty");
      output = resolve_path(base, o);
    }
    scene.film.lambda_min = get_float(f, wf, "lambda_min", scene.film.lambda_min);
    scene.film.lambda_max = get_float(f, wf, "lambda_max", scene.film.lambda_max);
    if (!(scene.film.lambda_min >= 300 && scene.film.lambda_max <= 1000 && scene.film.lambda_min < scene.film.lambda_max))
      fail_at(wf, str("sensor range must satisfy 300 ≤ lambda_min < lambda_max ≤ 1000 nm, got ", scene.film.lambda_min,
                      "–", scene.film.lambda_max));
    scene.film.exposure = get_float(f, wf, "exposure", 0.f, -kMaxExposure, kMaxExposure);
  }
  scene.film.output = options.output ? *options.output : output;
  if (has(root, "integrator")) {
    const json& g = root["integrator"];
    Where wg = w["integrator"];
    check_keys(g, wg, {"spp", "max_depth", "rr_depth", "seed", "threads"});
    auto& s = scene.integrator;
    s.spp = get_int(g, wg, "spp", s.spp, 1, 1 << 24);
    s.max_depth = get_int(g, wg, "max_depth", s.max_depth, 1, 1024);
    s.rr_depth = get_int(g, wg, "rr_depth", s.rr_depth, 1, 1 << 30);
    s.seed = uint64_t(get_int(g, wg, "seed", int(s.seed), 0, 1 << 30));
    s.threads = get_int(g, wg, "threads", s.threads, 0, 4096);  // more than the machine has: capped by render()
  }
  if (options.spp) scene.integrator.spp = *options.spp;
  if (options.seed) scene.integrator.seed = *options.seed;
  if (options.threads) scene.integrator.threads = *options.threads;
  if (options.width) scene.film.width = *options.width;
  if (options.height) scene.film.height = *options.height;
  if (scene.integrator.spp < 1 || scene.film.width < 1 || scene.film.height < 1)
    fail(path, ": spp and resolution must be ≥ 1");
  if (int64_t(scene.film.width) * scene.film.height > kMaxImagePixels)
    fail(path, ": film ", scene.film.width, "×", scene.film.height, " is ",
         int64_t(scene.film.width) * scene.film.height, " pixels; at most ", kMaxImagePixels,
         " (what facet compare and facet merge read back)");
  if (options.check_memory)
    require_memory(film_render_bytes(scene.film.width, scene.film.height),
                   str(path, ": a render of the film ", scene.film.width, "×", scene.film.height, " (",
                       int64_t(scene.film.width) * scene.film.height, " pixels",
                       options.width || options.height ? ", with --width/--height" : "", ")"));
  if (options.check_output) check_render_outputs(scene.film.output, options.output ? "-o" : path + ": key 'film.output'");

  std::vector<std::string> material_names = referenced_materials(root, w);
  std::map<std::string, int> material_index;
  std::vector<BrdfPtr> checked;  // analytic models, built by their check
  for (const auto& name : material_names) {
    checked.push_back(check_material(root["materials"][name], w["materials"][name], base));
    material_index[name] = int(material_index.size());
  }

  const json& shapes = root["shapes"];
  if (shapes.empty()) fail_at(w["shapes"], "the scene has no shapes");
  scene.shapes.reserve(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    const json& s = shapes[i];
    Where ws = w["shapes"][i];
    Shape shape;
    std::string label;
    shape.mesh = parse_geometry(s, ws, base, &label);
    shape.name = str("shapes[", i, "] (", label, ")");
    check_mesh(shape.mesh, ws, label);
    if (get_bool(s, ws, "flip_normals", false)) shape.mesh.flip();
    shape.tangent = parse_tangent(s, ws);
    if (has(s, "material")) shape.material = material_index.at(s.at("material").get<std::string>());
    scene.shapes.push_back(std::move(shape));
  }
  // Area lights point at the meshes, which no longer move.
  scene.area_lights.reserve(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    const json& s = shapes[i];
    if (!has(s, "emission")) continue;
    Where ws = w["shapes"][i];
    Spectrum e = parse_spectrum(s.at("emission"), ws["emission"], SpectrumUse::Emission);
    scene.shapes[i].light = int(scene.area_lights.size());
    scene.area_lights.emplace_back(&scene.shapes[i].mesh, e, get_bool(s, ws, "two_sided_emission", false));
  }
  if (has(root, "environment")) scene.environment = parse_environment(root["environment"], w["environment"], base);

  // 2. The materials, now that the rest of the scene is known to be good: first those that
  // load in seconds, then those that fit a measured file (minutes), so that a bad file of one
  // material is never reported only after another one's fit.
  std::vector<std::optional<Material>> loaded(material_names.size());
  for (bool fits : {false, true})
    for (size_t k = 0; k < material_names.size(); ++k) {
      const std::string& name = material_names[k];
      const json& j = root["materials"][name];
      Where wm = w["materials"][name];
      if (material_needs_fit(j, wm, base, options) == fits)
        loaded[k] = load_material(name, j, wm, base, scene.film, options, checked[k]);
    }
  for (auto& m : loaded) scene.materials.push_back(std::move(*m));

  scene.embree = std::make_unique<EmbreeScene>();
  for (auto& s : scene.shapes) s.mesh.build_corner_normals();  // the meshes are final now
  for (const auto& s : scene.shapes) scene.embree->add_mesh(s.mesh);
  scene.embree->commit();
  return scene;
}

}  // namespace facet::render
