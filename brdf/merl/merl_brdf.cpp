// PLACEHOLDER until the MERL reader lands (issue 2).
#include "brdf/merl/merl_brdf.h"

#include "brdf/util/error.h"

namespace facet {
BrdfPtr load_merl(const std::string& path) { fail(path, ": MERL reader not built yet"); }
std::string describe_merl(const std::string& path) { fail(path, ": MERL reader not built yet"); }
}  // namespace facet
