// MERL isotropic RGB BRDF (Matusik et al. 2003) as a facet BRDF. PLACEHOLDER until issue 2's
// MERL work lands: the real header replaces this file.
#pragma once

#include <string>

#include "brdf/brdf.h"

namespace facet {
BrdfPtr load_merl(const std::string& path);
std::string describe_merl(const std::string& path);
}  // namespace facet
