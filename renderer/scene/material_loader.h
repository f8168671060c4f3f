// Building the BRDF of one named material of a scene file: diffuse (Lambertian with a
// spectrum or an sRGB colour), any analytic model of brdf/model_registry.h (the other keys
// are its parameters), a measured file (.bsdf/.binary), a factored file (.fbrdf), or
// `compressed` (a measured file fitted through compress/). Only the film's wavelength range
// is loaded.
#pragma once

#include "renderer/scene/json_util.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/scene_loader.h"

namespace facet::render {

/// j: the material's JSON object; base_dir: the scene file's folder; checked: what
/// check_material returned for it (an analytic model is not built twice).
Material load_material(const std::string& name, const json_util::json& j, const json_util::Where& w,
                       const std::string& base_dir, const FilmSettings& film, const SceneOptions& options,
                       BrdfPtr checked = nullptr);

/// Check a material's JSON without loading any file: the type is known, the keys are the
/// type's, numbers fit, files exist and are not the scene file itself, a preset exists, and an
/// analytic model's parameters are its own and in range — by building it (it is returned; null
/// for the other types). Scene loading checks every material this way before it loads the first.
BrdfPtr check_material(const json_util::json& j, const json_util::Where& w, const std::string& base_dir);

/// True if loading the material fits a measured file (a `compressed` material, or a `measured`
/// one in Compressed mode with no fit given in options.fitted): seconds to minutes. Scene
/// loading loads these last, so that a bad file of any other material is reported first.
bool material_needs_fit(const json_util::json& j, const json_util::Where& w, const std::string& base_dir,
                        const SceneOptions& options);

/// The absolute path of a material's measured file, if it is a measured or compressed one.
std::optional<std::string> measured_material_file(const json_util::json& j, const json_util::Where& w,
                                                  const std::string& base_dir);

/// Resolve a path written in the scene file against the scene file's folder.
std::string resolve_path(const std::string& base_dir, const std::string& path);

}  // namespace facet::render
