// PLACEHOLDER until the RGL reader lands (issue 2).
#include "brdf/rgl/rgl_brdf.h"

#include "brdf/util/error.h"

namespace facet {
BrdfPtr load_rgl(const std::string& path, const LoadOptions&) { fail(path, ": RGL reader not built yet"); }
std::string describe_rgl(const std::string& path) { fail(path, ": RGL reader not built yet"); }
}  // namespace facet
