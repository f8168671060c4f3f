// Material file dispatch for the command line (see material_files.h).
#include "app/material_files.h"

#include "compress/compress.h"

namespace facet::app {

BrdfPtr load_material_file(const std::string& path, const LoadOptions& options) {
  if (compress::is_fbrdf(path)) return compress::load_fbrdf(path);
  return load_measured(path, options);
}

std::string describe_material_file(const std::string& path) {
  if (compress::is_fbrdf(path)) return compress::describe_fbrdf(path);
  return describe_measured(path);
}

}  // namespace facet::app
