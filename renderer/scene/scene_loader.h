// Loading a JSON scene file (format: scenes/README.md) into a Scene, with the overrides the
// command line and `facet run` need: spp, seed, threads, resolution, output, and the swap of
// every measured material for its compressed counterpart. Paths in the file are relative to
// it. Errors are facet::Error naming the file and the key. The whole file is checked — every
// number against its stated range (scenes/README.md "Numbers"), the shapes and their mesh
// files, the lights, the output — before the first material is loaded.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "compress/compress.h"
#include "renderer/scene/scene.h"

namespace facet::render {

enum class MaterialMode {
  Reference,   ///< measured materials are the measured files themselves
  Compressed,  ///< measured materials become compress::compressed_from_file(file, compress)
};

struct SceneOptions {
  MaterialMode mode = MaterialMode::Reference;
  /// Used in Compressed mode and for `compressed` materials (whose "preset" key, if given,
  /// wins). lambda_min/max are always replaced by the film's sensor range.
  compress::CompressOptions compress;
  /// Compressed mode: fits already made, by measured file (the resolved path, as in
  /// Material::file). A `measured` material whose file is here takes this BRDF as it is, with
  /// no fit and no cache look-up (which would hash the whole file again): `facet run` fits
  /// first, then loads the compressed scene.
  std::map<std::string, BrdfPtr> fitted;
  std::optional<int> spp, threads, width, height;
  std::optional<uint64_t> seed;
  std::optional<std::string> output;  ///< output path without extension
  /// Check that the output can be written (render_files.h check_render_outputs) before
  /// anything is loaded; `facet run`, which writes elsewhere, turns it off.
  bool check_output = true;
  /// Refuse a film whose render does not fit the memory this machine has now (film_render_bytes
  /// against memory_budget); off where the scene is read to plan renders made elsewhere.
  bool check_memory = true;
};

Scene load_scene(const std::string& path, const SceneOptions& options = {});

/// The measured files (absolute paths) that the scene's shapes reference, from the JSON alone:
/// nothing is loaded. Same order as Scene::measured_files().
std::vector<std::string> list_measured_materials(const std::string& path);

}  // namespace facet::render
