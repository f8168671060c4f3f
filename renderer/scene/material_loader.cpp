// Scene materials (see material_loader.h).
#include "renderer/scene/material_loader.h"

#include <algorithm>
#include <filesystem>

#include "brdf/measured_file.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/util/error.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "renderer/scene/spectrum_json.h"
#include "renderer/materials/diffuse.h"

namespace facet::render {

using namespace json_util;
namespace fs = std::filesystem;

std::string resolve_path(const std::string& base_dir, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return p.lexically_normal().string();
}

static std::string require_file(const json& j, const Where& w, const std::string& base_dir) {
  std::string file = resolve_path(base_dir, require_string(j, w, "file"));
  if (!fs::is_regular_file(file)) fail_at(w["file"], "file not found: " + file);
  std::error_code ec;
  if (fs::equivalent(file, w.file, ec))
    fail_at(w["file"], "names the scene file itself; expected a material file (.bsdf, .binary or .fbrdf)");
  return file;
}

std::optional<std::string> measured_material_file(const json& j, const Where& w, const std::string& base_dir) {
  std::string type = require_string(j, w, "type");
  if (type != "measured" && type != "compressed") return std::nullopt;
  return resolve_path(base_dir, require_string(j, w, "file"));
}

// A parameter value of an analytic model as the "key=value" text ModelParams expects.
static std::string param_text(const json& v, const Where& w) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number()) {
    to_float(v, w);  // finite and within float's range
    return v.dump();
  }
  if (v.is_array()) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) {
      to_float(v[i], w[i]);
      s += (i ? "," : "") + v[i].dump();
    }
    return s;
  }
  fail_at(w, "expected a number, string, boolean or array of numbers, got " + type_name(v));
}

// An analytic model's parameters: every key but "type".
static ModelParams model_params(const json& j, const Where& w) {
  ModelParams params;
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "type") params.set(it.key(), param_text(it.value(), w[it.key()]));
  return params;
}

BrdfPtr check_material(const json& j, const Where& w, const std::string& base_dir) {
  if (!j.is_object()) fail_at(w, "expected a material object, got " + type_name(j));
  std::string type = require_string(j, w, "type");
  try {
    if (type == "diffuse") {
      check_keys(j, w, {"type", "reflectance", "two_sided"});
      if (has(j, "reflectance")) parse_spectrum(j.at("reflectance"), w["reflectance"], SpectrumUse::Reflectance);
      get_bool(j, w, "two_sided", false);
    } else if (type == "measured" || type == "fbrdf") {
      check_keys(j, w, {"type", "file"});
      require_file(j, w, base_dir);
    } else if (type == "compressed") {
      check_keys(j, w, {"type", "file", "preset"});
      require_file(j, w, base_dir);
      std::string preset = get_string(j, w, "preset", "default");
      auto names = compress::preset_names();
      if (std::find(names.begin(), names.end(), preset) == names.end()) {
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        fail_at(w["preset"], "unknown preset '" + preset + "'; expected one of: " + list);
      }
    } else {
      auto models = list_models();
      if (std::none_of(models.begin(), models.end(), [&](const ModelInfo& m) { return m.name == type; })) {
        std::string list = "diffuse, measured, fbrdf, compressed";
        for (const auto& m : models) list += ", " + m.name;
        fail_at(w["type"], "unknown material type '" + type + "'; expected one of: " + list);
      }
      // Only the registry knows a model's parameter names and ranges: building the model is
      // the check (cheap: morpho's albedo table, the costliest, takes ~0.2 s).
      return make_model(type, model_params(j, w));
    }
  } catch (const Error& e) {
    std::string msg = e.what();
    if (msg.rfind(w.file + ": ", 0) != 0) fail_at(w, msg);
    throw;
  }
  return nullptr;
}

bool material_needs_fit(const json& j, const Where& w, const std::string& base_dir, const SceneOptions& options) {
  std::string type = require_string(j, w, "type");
  if (type == "compressed") return true;
  if (type != "measured" || options.mode != MaterialMode::Compressed) return false;
  return !options.fitted.count(resolve_path(base_dir, require_string(j, w, "file")));
}

Material load_material(const std::string& name, const json& j, const Where& w, const std::string& base_dir,
                       const FilmSettings& film, const SceneOptions& options, BrdfPtr checked) {
  Material m;
  m.name = name;
  m.type = require_string(j, w, "type");
  compress::CompressOptions copt = options.compress;
  copt.lambda_min = film.lambda_min;
  copt.lambda_max = film.lambda_max;
  LoadOptions lopt;
  lopt.lambda_min = film.lambda_min;
  lopt.lambda_max = film.lambda_max;
  try {
    if (m.type == "diffuse") {
      check_keys(j, w, {"type", "reflectance", "two_sided"});
      Spectrum s = has(j, "reflectance") ? parse_spectrum(j.at("reflectance"), w["reflectance"], SpectrumUse::Reflectance)
                                         : Spectrum::constant(0.5f);
      m.kind = MaterialKind::Diffuse;
      m.brdf = std::make_shared<DiffuseBrdf>(s, get_bool(j, w, "two_sided", false));
    } else if (m.type == "measured") {
      check_keys(j, w, {"type", "file"});
      m.file = require_file(j, w, base_dir);
      if (options.mode == MaterialMode::Compressed) {
        m.kind = MaterialKind::Compressed;
        auto fitted = options.fitted.find(m.file);
        m.brdf = fitted != options.fitted.end() ? fitted->second : compress::compressed_from_file(m.file, copt);
      } else {
        m.kind = MaterialKind::Measured;
        m.brdf = load_measured(m.file, lopt);
      }
    } else if (m.type == "fbrdf") {
      check_keys(j, w, {"type", "file"});
      m.file = require_file(j, w, base_dir);
      m.kind = MaterialKind::Factored;
      // An .fbrdf, or a corrected fit (compress/corrected_fit.h: decoded to the file's tables).
      m.brdf = compress::is_corrected_fit(m.file) ? compress::load_corrected_fit(m.file, lopt) : compress::load_fbrdf(m.file);
    } else if (m.type == "compressed") {
      check_keys(j, w, {"type", "file", "preset"});
      m.file = require_file(j, w, base_dir);
      copt.preset = get_string(j, w, "preset", copt.preset);
      m.kind = MaterialKind::Compressed;
      m.brdf = compress::compressed_from_file(m.file, copt);
    } else {
      // Any analytic model: every other key is one of its parameters.
      m.kind = MaterialKind::Analytic;
      m.brdf = checked ? checked : make_model(m.type, model_params(j, w));
    }
  } catch (const Error& e) {
    // Errors of the material's own file name that file: say which key of the scene led there.
    std::string msg = e.what();
    if (msg.rfind(w.file + ": ", 0) != 0) fail_at(w, msg);
    throw;
  }
  if (!m.brdf) fail_at(w, "material could not be built");
  return m;
}

}  // namespace facet::render
