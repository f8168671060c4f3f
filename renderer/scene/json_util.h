// Typed access to a scene file's JSON with errors that name the file and the key path
// ("scene.json: shapes[1].radius: expected a number, got string"), and a check that rejects
// unknown keys so that a typo is an error rather than a silent default.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "brdf/vec.h"

namespace facet::render::json_util {

using nlohmann::json;

/// Where a value is: the scene file and the key path inside it.
struct Where {
  std::string file, key;
  Where operator[](const std::string& child) const { return {file, key.empty() ? child : key + "." + child}; }
  Where operator[](size_t index) const { return {file, key + "[" + std::to_string(index) + "]"}; }
};

[[noreturn]] void fail_at(const Where& w, const std::string& message);
std::string type_name(const json& j);

/// Parse a scene file's text. Errors name the file, the line and column, and the key path the
/// parser was in ("scene.json: key 'camera.position[2]': the number 1e400 is too large ...");
/// a key given twice in one object is an error too (JSON would keep the last silently).
json parse_json(const std::string& text, const std::string& file);

/// The largest magnitude of a position or length in a scene (scene units): beyond it, products
/// of coordinates (areas, cross products) leave float's range. Scene numbers are checked
/// against stated ranges like this one, each error naming the key and the value.
inline constexpr float kMaxCoordinate = 1e6f;

void check_keys(const json& obj, const Where& w, std::initializer_list<const char*> allowed);
const json& require(const json& obj, const Where& w, const std::string& key);
bool has(const json& obj, const std::string& key);

/// A number: finite, representable as a float, and in [lo, hi] (errors name the key and value).
float to_float(const json& j, const Where& w, float lo = -3.4e38f, float hi = 3.4e38f);
float get_float(const json& obj, const Where& w, const std::string& key, float fallback,
                float lo = -3.4e38f, float hi = 3.4e38f);
float require_float(const json& obj, const Where& w, const std::string& key, float lo = -3.4e38f,
                    float hi = 3.4e38f);
int get_int(const json& obj, const Where& w, const std::string& key, int fallback, int min_value, int max_value);
bool get_bool(const json& obj, const Where& w, const std::string& key, bool fallback);
std::string get_string(const json& obj, const Where& w, const std::string& key, const std::string& fallback);
std::string require_string(const json& obj, const Where& w, const std::string& key);
/// [x, y, z], each component within ±limit.
Vec3 as_vec3(const json& j, const Where& w, float limit = kMaxCoordinate);
Vec3 get_vec3(const json& obj, const Where& w, const std::string& key, const Vec3& fallback,
              float limit = kMaxCoordinate);
Vec3 require_vec3(const json& obj, const Where& w, const std::string& key, float limit = kMaxCoordinate);

}  // namespace facet::render::json_util
