// Named model parameters (see params.h).
#include "brdf/params.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "brdf/util/error.h"

namespace facet {

ModelParams ModelParams::parse(const std::vector<std::string>& kvs, const std::string& context) {
  ModelParams p;
  p.context_ = context;
  for (const auto& kv : kvs) {
    auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      fail(context, ": parameter '", kv, "' is not of the form key=value");
    p.values_[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return p;
}

static float parse_float(const std::string& ctx, const std::string& key, const std::string& s) {
  char* end = nullptr;
  float v = std::strtof(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    fail(ctx, ": parameter '", key, "' must be a finite number, got '", s, "'");
  return v;
}

float ModelParams::get_float(const std::string& key, float fallback) const {
  used_.insert(key);
  auto it = values_.find(key);
  return it == values_.end() ? fallback : parse_float(context_, key, it->second);
}

int ModelParams::get_int(const std::string& key, int fallback) const {
  used_.insert(key);
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  long v = std::strtol(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0' || v < -1000000000L || v > 1000000000L)
    fail(context_, ": parameter '", key, "' must be an integer, got '", it->second, "'");
  return static_cast<int>(v);
}

std::string ModelParams::get_string(const std::string& key, const std::string& fallback) const {
  used_.insert(key);
  auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

std::vector<float> ModelParams::get_floats(const std::string& key,
                                           const std::vector<float>& fallback) const {
  used_.insert(key);
  auto it = values_.find(key);
  if (it == values_.end()) return fallback;
  std::vector<float> out;
  std::stringstream ss(it->second);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parse_float(context_, key, item));
  if (out.empty()) fail(context_, ": parameter '", key, "' needs at least one number");
  return out;
}

void ModelParams::check_unused(const std::string& what) const {
  std::string unknown;
  for (const auto& [k, v] : values_)
    if (!used_.count(k)) unknown += (unknown.empty() ? "" : ", ") + k;
  if (!unknown.empty()) fail(context_, ": unknown parameter(s) for ", what, ": ", unknown);
}

}  // namespace facet
