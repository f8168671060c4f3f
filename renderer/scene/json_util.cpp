// Typed JSON access with located errors (see json_util.h).
#include "renderer/scene/json_util.h"

#include <cfloat>
#include <cmath>
#include <set>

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

namespace {

// Builds the DOM (nlohmann's own SAX DOM builder) while keeping the key path, so that a parse
// error can say where it is; refuses duplicate keys.
class LocatingParser {
 public:
  using Dom = nlohmann::detail::json_sax_dom_parser<json>;
  explicit LocatingParser(json& root) : dom_(root, false) {}

  bool null() { return value(dom_.null()); }
  bool boolean(bool v) { return value(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return value(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return value(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const std::string& s) { return value(dom_.number_float(v, s)); }
  bool string(std::string& v) { return value(dom_.string(v)); }
  bool binary(json::binary_t& v) { return value(dom_.binary(v)); }
  bool start_object(std::size_t n) {
    stack_.push_back({false, 0, "", {}});
    return dom_.start_object(n);
  }
  bool key(std::string& k) {
    Frame& f = stack_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      duplicate_ = true;
      return false;
    }
    return dom_.key(k);
  }
  bool end_object() {
    stack_.pop_back();
    return value(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    stack_.push_back({true, 0, "", {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    stack_.pop_back();
    return value(dom_.end_array());
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& ex) {
    error_ = ex.what();
    error_id_ = ex.id;
    position_ = position;
    token_ = token;
    return false;
  }

  std::string path() const {
    std::string p;
    for (const Frame& f : stack_) {
      if (f.array) p += "[" + std::to_string(f.index) + "]";
      else if (!f.key.empty()) p += (p.empty() ? "" : ".") + f.key;
    }
    return p;
  }
  bool duplicate_ = false;
  std::string error_, token_;
  int error_id_ = 0;
  std::size_t position_ = 0;

 private:
  struct Frame {
    bool array;
    size_t index;
    std::string key;
    std::set<std::string> keys;
  };
  bool value(bool ok) {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
    return ok;
  }
  Dom dom_;
  std::vector<Frame> stack_;
};

}  // namespace

json parse_json(const std::string& text, const std::string& file) {
  json root;
  LocatingParser p(root);
  bool ok = json::sax_parse(text, &p, json::input_format_t::json, true);  // strict: nothing after the value
  if (ok) return root;
  const Where w{file, p.path()};
  if (p.duplicate_) fail_at(w, "given twice in one object (JSON would keep only the last)");
  // Line and column of the byte the parser stopped at.
  size_t line = 1, col = 1;
  for (size_t i = 0; i < std::min(p.position_, text.size()); ++i) {
    if (text[i] == '\n') line = line + 1, col = 1;
    else ++col;
  }
  if (p.error_id_ == 406)  // out_of_range.406: a number that overflows double
    fail_at(w, str("line ", line, ": the number ", p.token_, " is too large (scene numbers must be finite and "
                   "within ±3.4e38, the range of a float)"));
  if (p.error_.empty()) fail_at(w, str("not valid JSON (line ", line, ", column ", col, ")"));
  fail_at(w, str("not valid JSON: ", json_message(p.error_)));
}

float to_float(const json& j, const Where& w, float lo, float hi) {
  if (!j.is_number()) fail_at(w, "expected a number, got " + type_name(j));
  double v = j.get<double>();
  if (!std::isfinite(v) || std::fabs(v) > FLT_MAX)
    fail_at(w, "the number " + j.dump() + " does not fit in a float (scene numbers must be finite and within ±3.4e38)");
  if (v < lo || v > hi) fail_at(w, str("expected a number in [", lo, ", ", hi, "], got ", j.dump()));
  return float(v);
}

float get_float(const json& obj, const Where& w, const std::string& key, float fallback, float lo, float hi) {
  return has(obj, key) ? to_float(obj.at(key), w[key], lo, hi) : fallback;
}

float require_float(const json& obj, const Where& w, const std::string& key, float lo, float hi) {
  return to_float(require(obj, w, key), w[key], lo, hi);
}

int get_int(const json& obj, const Where& w, const std::string& key, int fallback, int lo, int hi) {
  if (!has(obj, key)) return fallback;
  const json& j = obj.at(key);
  if (!j.is_number_integer() && !(j.is_number() && std::floor(j.get<double>()) == j.get<double>()))
    fail_at(w[key], "expected an integer, got " + type_name(j));
  double v = j.get<double>();
  if (!(v >= lo && v <= hi)) fail_at(w[key], str("expected an integer in [", lo, ", ", hi, "], got ", j.dump()));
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

Vec3 as_vec3(const json& j, const Where& w, float limit) {
  if (!j.is_array() || j.size() != 3)
    fail_at(w, "expected an array of 3 numbers, got " + (j.is_array() ? str("an array of ", j.size()) : type_name(j)));
  return {to_float(j[0], w[0], -limit, limit), to_float(j[1], w[1], -limit, limit), to_float(j[2], w[2], -limit, limit)};
}

Vec3 get_vec3(const json& obj, const Where& w, const std::string& key, const Vec3& fallback, float limit) {
  return has(obj, key) ? as_vec3(obj.at(key), w[key], limit) : fallback;
}

Vec3 require_vec3(const json& obj, const Where& w, const std::string& key, float limit) {
  return as_vec3(require(obj, w, key), w[key], limit);
}

}  // namespace facet::render::json_util
