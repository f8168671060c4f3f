// Named parameters for analytic models ("alpha_x=0.1", "metal=gold"), as given on the command
// line (facet measure --param) or in a scene file. Typed getters validate values; keys that no
// model read are reported by check_unused(), so a typo is an error, not a silent default.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace facet {

class ModelParams {
 public:
  ModelParams() = default;
  /// Parse "key=value" strings; context names the source in errors ("--param", "scene.json").
  static ModelParams parse(const std::vector<std::string>& key_values, const std::string& context);

  void set(const std::string& key, const std::string& value) { values_[key] = value; }
  bool has(const std::string& key) const { return values_.count(key) != 0; }

  float get_float(const std::string& key, float fallback) const;
  int get_int(const std::string& key, int fallback) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  /// Comma-separated floats ("0.2,0.4,0.8").
  std::vector<float> get_floats(const std::string& key, const std::vector<float>& fallback) const;

  /// Throw naming every key that no getter asked for.
  void check_unused(const std::string& what) const;
  const std::map<std::string, std::string>& values() const { return values_; }
  std::string context() const { return context_; }

 private:
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> used_;
  std::string context_ = "parameters";
};

}  // namespace facet
