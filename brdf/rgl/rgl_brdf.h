// RGL measured BSDF (Dupuy & Jakob 2018) as a facet BRDF. PLACEHOLDER until issue 2's RGL
// work lands: the real header replaces this file.
#pragma once

#include <string>

#include "brdf/measured_file.h"

namespace facet {
BrdfPtr load_rgl(const std::string& path, const LoadOptions& options);
std::string describe_rgl(const std::string& path);
}  // namespace facet
