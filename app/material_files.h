// Open any material file facet reads — RGL .bsdf, MERL .binary, compressed .fbrdf — and
// describe it, choosing the reader from the file's magic bytes.
#pragma once

#include <string>

#include "brdf/measured_file.h"

namespace facet::app {

BrdfPtr load_material_file(const std::string& path, const LoadOptions& options = {});
std::string describe_material_file(const std::string& path);

}  // namespace facet::app
