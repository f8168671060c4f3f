// Scene-file spectra (see spectrum_json.h).
#include "renderer/scene/spectrum_json.h"

#include "brdf/util/error.h"

namespace facet::render {

using namespace json_util;

// Stated ranges of spectrum values (scenes/README.md "Numbers").
constexpr float kMaxValue = 1e6f;           // radiance, reflectance, scale
constexpr float kMinKelvin = 100.f, kMaxKelvin = 1e5f;
constexpr float kMinTableNm = 100.f, kMaxTableNm = 1e4f;

static Rgb parse_rgb(const json& j, const Where& w) {
  Vec3 v = as_vec3(j, w, kMaxValue);
  for (int c = 0; c < 3; ++c)
    if (!(v[c] >= 0)) fail_at(w[size_t(c)], str("expected a value ≥ 0, got ", j[c].dump()));
  return {v.x, v.y, v.z};
}

// A reflectance colour must be one (each channel in [0, 1]).
static Rgb reflectance_rgb(const json& j, const Where& w) {
  Rgb rgb = parse_rgb(j, w);
  for (int c = 0; c < 3; ++c)
    if (rgb[c] > 1.f) fail_at(w[size_t(c)], str("a reflectance colour must be within [0, 1], got ", j[c].dump()));
  return rgb;
}

static float scale_of(const json& j, const Where& w) { return get_float(j, w, "scale", 1.f, 0.f, kMaxValue); }

static Spectrum checked(Spectrum s, const Where& w, SpectrumUse use) {
  if (use == SpectrumUse::Reflectance && s.max_value() > 1.f + 1e-6f)
    fail_at(w, str("a reflectance must not exceed 1, got up to ", s.max_value()));
  return s;
}

Spectrum parse_spectrum(const json& j, const Where& w, SpectrumUse use) {
  try {
    if (j.is_number()) return checked(Spectrum::constant(to_float(j, w, 0.f, kMaxValue)), w, use);
    if (j.is_string()) {
      if (j.get<std::string>() == "d65") return checked(Spectrum::d65(1.f), w, use);
      fail_at(w, "unknown spectrum '" + j.get<std::string>() + "'; expected \"d65\", a number, [r, g, b] or an object");
    }
    if (j.is_array()) {
      if (use == SpectrumUse::Reflectance) return Spectrum::rgb_reflectance(reflectance_rgb(j, w));
      return Spectrum::rgb_illuminant(parse_rgb(j, w));
    }
    if (!j.is_object()) fail_at(w, "expected a spectrum (number, \"d65\", [r, g, b] or object), got " + type_name(j));
    std::string type = require_string(j, w, "type");
    if (type == "constant") {
      check_keys(j, w, {"type", "value"});
      return checked(Spectrum::constant(require_float(j, w, "value", 0.f, kMaxValue)), w, use);
    }
    if (type == "d65") {
      check_keys(j, w, {"type", "scale"});
      return checked(Spectrum::d65(scale_of(j, w)), w, use);
    }
    if (type == "blackbody") {
      check_keys(j, w, {"type", "temperature", "scale"});
      return checked(Spectrum::blackbody(require_float(j, w, "temperature", kMinKelvin, kMaxKelvin), scale_of(j, w)), w,
                     use);
    }
    if (type == "rgb") {
      check_keys(j, w, {"type", "rgb", "scale"});
      float scale = scale_of(j, w);
      if (use == SpectrumUse::Reflectance) {
        if (scale != 1.f) fail_at(w["scale"], "not allowed for a reflectance; scale the colour instead");
        return Spectrum::rgb_reflectance(reflectance_rgb(require(j, w, "rgb"), w["rgb"]));
      }
      return Spectrum::rgb_illuminant(parse_rgb(require(j, w, "rgb"), w["rgb"]), scale);
    }
    if (type == "table") {
      check_keys(j, w, {"type", "wavelengths", "values", "scale"});
      const json& l = require(j, w, "wavelengths");
      const json& v = require(j, w, "values");
      if (!l.is_array() || !v.is_array() || l.size() != v.size() || l.empty())
        fail_at(w, "'wavelengths' and 'values' must be arrays of the same non-zero length");
      std::vector<float> lv, vv;
      for (size_t i = 0; i < l.size(); ++i) {
        lv.push_back(to_float(l[i], w["wavelengths"][i], kMinTableNm, kMaxTableNm));
        vv.push_back(to_float(v[i], w["values"][i], 0.f, kMaxValue));
        if (i > 0 && !(lv[i] > lv[i - 1]))
          fail_at(w["wavelengths"][i], str("wavelengths must increase: ", l[i].dump(), " follows ", l[i - 1].dump()));
      }
      return checked(Spectrum::table(SpectrumTable(lv, vv), scale_of(j, w)), w, use);
    }
    fail_at(w["type"], "unknown spectrum type '" + type + "'; expected constant, d65, blackbody, rgb or table");
  } catch (const Error& e) {
    std::string msg = e.what();
    if (msg.rfind(w.file + ": ", 0) != 0) fail_at(w, msg);  // not located in the scene file yet
    throw;
  }
}

}  // namespace facet::render
