// Spectra in scene files: a number (constant), "d65", an [r, g, b] sRGB triple, or an object
// {"type": "constant"|"d65"|"blackbody"|"rgb"|"table", ...} (scenes/README.md).
#pragma once

#include "renderer/scene/json_util.h"
#include "renderer/spectrum/spectrum_curve.h"

namespace facet::render {

enum class SpectrumUse { Reflectance, Emission };

Spectrum parse_spectrum(const json_util::json& j, const json_util::Where& w, SpectrumUse use);

}  // namespace facet::render
