// Scene-file spectra (see spectrum_json.h).
#include "renderer/scene/spectrum_json.h"

#include "brdf/util/error.h"

namespace facet::render {

using namespace json_util;

static Rgb parse_rgb(const json& j, const Where& w) {
  Vec3 v = as_vec3(j, w);
  return {v.x, v.y, v.z};
}

static Spectrum checked(Spectrum s, const Where& w, SpectrumUse use) {
  if (use == SpectrumUse::Reflectance && s.max_value() > 1.f + 1e-6f)
    fail_at(w, str("a reflectance must not exceed 1, got up to ", s.max_value()));
  return s;
}

Spectrum parse_spectrum(const json& j, const Where& w, SpectrumUse use) {
  try {
    if (j.is_number()) {
      float v = j.get<float>();
      if (!(v >= 0)) fail_at(w, "expected a value ≥ 0");
      return checked(Spectrum::constant(v), w, use);
    }
    if (j.is_string()) {
      if (j.get<std::string>() == "d65") return checked(Spectrum::d65(1.f), w, use);
      fail_at(w, "unknown spectrum '" + j.get<std::string>() + "'; expected \"d65\", a number, [r, g, b] or an object");
    }
    if (j.is_array()) {
      Rgb rgb = parse_rgb(j, w);
      return use == SpectrumUse::Reflectance ? Spectrum::rgb_reflectance(rgb) : Spectrum::rgb_illuminant(rgb);
    }
    if (!j.is_object()) fail_at(w, "expected a spectrum (number, \"d65\", [r, g, b] or object), got " + type_name(j));
    std::string type = require_string(j, w, "type");
    if (type == "constant") {
      check_keys(j, w, {"type", "value"});
      float v = require_float(j, w, "value");
      if (!(v >= 0)) fail_at(w["value"], "expected a value ≥ 0");
      return checked(Spectrum::constant(v), w, use);
    }
    if (type == "d65") {
      check_keys(j, w, {"type", "scale"});
      return checked(Spectrum::d65(get_float(j, w, "scale", 1.f)), w, use);
    }
    if (type == "blackbody") {
      check_keys(j, w, {"type", "temperature", "scale"});
      return checked(Spectrum::blackbody(require_float(j, w, "temperature"), get_float(j, w, "scale", 1.f)), w, use);
    }
    if (type == "rgb") {
      check_keys(j, w, {"type", "rgb", "scale"});
      Rgb rgb = parse_rgb(require(j, w, "rgb"), w["rgb"]);
      float scale = get_float(j, w, "scale", 1.f);
      if (use == SpectrumUse::Reflectance) {
        if (scale != 1.f) fail_at(w["scale"], "not allowed for a reflectance; scale the colour instead");
        return Spectrum::rgb_reflectance(rgb);
      }
      return Spectrum::rgb_illuminant(rgb, scale);
    }
    if (type == "table") {
      check_keys(j, w, {"type", "wavelengths", "values", "scale"});
      const json& l = require(j, w, "wavelengths");
      const json& v = require(j, w, "values");
      if (!l.is_array() || !v.is_array() || l.size() != v.size() || l.empty())
        fail_at(w, "'wavelengths' and 'values' must be arrays of the same non-zero length");
      std::vector<float> lv, vv;
      for (size_t i = 0; i < l.size(); ++i) {
        if (!l[i].is_number() || !v[i].is_number()) fail_at(w, "table entries must be numbers");
        lv.push_back(l[i].get<float>());
        vv.push_back(v[i].get<float>());
        if (!(vv.back() >= 0)) fail_at(w["values"][i], "expected a value ≥ 0");
      }
      return checked(Spectrum::table(SpectrumTable(lv, vv), get_float(j, w, "scale", 1.f)), w, use);
    }
    fail_at(w["type"], "unknown spectrum type '" + type + "'; expected constant, d65, blackbody, rgb or table");
  } catch (const Error& e) {
    std::string msg = e.what();
    if (msg.find(w.file) == std::string::npos) fail_at(w, msg);
    throw;
  }
}

}  // namespace facet::render
