// A loaded scene: camera, film, integrator settings, the materials its shapes use (BRDFs),
// the shapes as triangle meshes with their shading-frame rules and emission, the lights and
// the Embree BVH. Built by load_scene (scene_loader.h) from a JSON file (scenes/README.md).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "renderer/embree_device.h"
#include "renderer/geometry/mesh.h"
#include "renderer/lights/area_light.h"
#include "renderer/lights/environment.h"
#include "renderer/spectrum/spectrum_curve.h"

namespace facet::render {

struct Camera {
  Vec3 position{0, 1, 4}, look_at{0, 0.5f, 0}, up{0, 1, 0};
  float fov_deg = 35.f;  ///< vertical field of view
};

struct FilmSettings {
  int width = 256, height = 256;
  std::string output;  ///< output path without extension (absolute), may be empty
  float lambda_min = 360.f, lambda_max = 830.f;  ///< sensor range (nm)
  float exposure = 0.f;  ///< PNG exposure in stops
};

struct IntegratorSettings {
  int spp = 64;
  int max_depth = 8;       ///< maximum number of bounces (1: direct light only)
  int rr_depth = 3;        ///< Russian roulette from this bounce on (a large value: off)
  uint64_t seed = 1;
  int threads = 0;         ///< 0: every core
};

/// What kind of material, for reporting and for the measured → compressed swap.
enum class MaterialKind { Diffuse, Analytic, Measured, Factored, Compressed };

struct Material {
  std::string name;
  MaterialKind kind = MaterialKind::Diffuse;
  std::string type;  ///< as written in the scene ("diffuse", "ggx_conductor", "measured", ...)
  std::string file;  ///< absolute path of the material file, if any
  BrdfPtr brdf;
};

struct Shape {
  std::string name;       ///< "shapes[2] (obj meshes/bunny.obj)" for messages
  TriangleMesh mesh;
  int material = -1;      ///< index into Scene::materials; -1: pure emitter (black)
  TangentSpec tangent;
  int light = -1;         ///< index into Scene::area_lights, -1 if not emissive
};

struct Scene {
  std::string path;  ///< the scene file (absolute)
  std::string file_hash;  ///< FNV-1a of the scene file's bytes (hex), as load_scene read them
  Camera camera;
  FilmSettings film;
  IntegratorSettings integrator;
  std::vector<Material> materials;  ///< only those the shapes reference
  std::vector<Shape> shapes;        ///< shapes[i] is Embree geometry i
  std::vector<AreaLight> area_lights;
  std::unique_ptr<Environment> environment;  ///< null: black background
  std::unique_ptr<EmbreeScene> embree;

  /// Absolute paths of the measured files the scene's materials are (or were compressed
  /// from), without repeats, in the order of first use.
  std::vector<std::string> measured_files() const;
  size_t triangle_count() const;
};

}  // namespace facet::render
