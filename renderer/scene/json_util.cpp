// Typed JSON access with located errors (see json_util.h).
#include "renderer/scene/json_util.h"

#include <cmath>

#include "brdf/util/error.h"

namespace facet::render::json_util {

void fail_at(const Where& w, const std::string& message) {
  if (w.key.empty()) fail(w.file, ": ", message);
  fail(w.file, ": key '", w.key, "': ", message);
}

std::string type_name(const json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

void check_keys(const json& obj, const Where& w, std::initializer_list<const char*> allowed) {
  if (!obj.is_object()) fail_at(w, "expected an object, got " + type_name(obj));
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok |= it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail_at(w[it.key()], "unknown key; expected one of: " + list);
    }
  }
}

bool has(const json& obj, const std::string& key) { return obj.is_object() && obj.contains(key); }

const json& require(const json& obj, const Where& w, const std::string& key) {
  if (!has(obj, key)) fail_at(w[key], "missing");
  return obj.at(key);
}

static float to_float(const json& j, const Where& w) {
  if (!j.is_number()) fail_at(w, "expected a number, got " + type_name(j));
  double v = j.get<double>();
  if (!std::isfinite(v)) fail_at(w, "expected a finite number");
  return float(v);
}

float get_float(const json& obj, const Where& w, const std::string& key, float fallback) {
  return has(obj, key) ? to_float(obj.at(key), w[key]) : fallback;
}

float require_float(const json& obj, const Where& w, const std::string& key) {
  return to_float(require(obj, w, key), w[key]);
}

int get_int(const json& obj, const Where& w, const std::string& key, int fallback, int lo, int hi) {
  if (!has(obj, key)) return fallback;
  const json& j = obj.at(key);
  if (!j.is_number_integer() && !(j.is_number() && std::floor(j.get<double>()) == j.get<double>()))
    fail_at(w[key], "expected an integer, got " + type_name(j));
  double v = j.get<double>();
  if (v < lo || v > hi) fail_at(w[key], str("expected an integer in [", lo, ", ", hi, "], got ", v));
  return int(v);
}

bool get_bool(const json& obj, const Where& w, const std::string& key, bool fallback) {
  if (!has(obj, key)) return fallback;
  const json& j = obj.at(key);
  if (!j.is_boolean()) fail_at(w[key], "expected true or false, got " + type_name(j));
  return j.get<bool>();
}

std::string get_string(const json& obj, const Where& w, const std::string& key, const std::string& fallback) {
  if (!has(obj, key)) return fallback;
  const json& j = obj.at(key);
  if (!j.is_string()) fail_at(w[key], "expected a string, got " + type_name(j));
  return j.get<std::string>();
}

std::string require_string(const json& obj, const Where& w, const std::string& key) {
  const json& j = require(obj, w, key);
  if (!j.is_string()) fail_at(w[key], "expected a string, got " + type_name(j));
  return j.get<std::string>();
}

Vec3 as_vec3(const json& j, const Where& w) {
  if (!j.is_array() || j.size() != 3) fail_at(w, "expected an array of 3 numbers, got " + type_name(j));
  return {to_float(j[0], w[0]), to_float(j[1], w[1]), to_float(j[2], w[2])};
}

Vec3 get_vec3(const json& obj, const Where& w, const std::string& key, const Vec3& fallback) {
  return has(obj, key) ? as_vec3(obj.at(key), w[key]) : fallback;
}

Vec3 require_vec3(const json& obj, const Where& w, const std::string& key) {
  return as_vec3(require(obj, w, key), w[key]);
}

}  // namespace facet::render::json_util
