// Analytic models by name: make_model("ggx_conductor", params). Used by `facet measure
// --model`, by scene files, and by tests. list_models() gives the names and a one-line
// description of each, with its parameters.
#pragma once

#include <string>
#include <vector>

#include "brdf/brdf.h"
#include "brdf/params.h"

namespace facet {

struct ModelInfo {
  std::string name;
  std::string summary;  ///< one line: what it is and its parameters with defaults
};

/// Build the named analytic model; unknown names and unknown or invalid parameters throw.
BrdfPtr make_model(const std::string& name, const ModelParams& params);
std::vector<ModelInfo> list_models();

}  // namespace facet
