// `facet info FILE...`: format, isotropy, incidences, bands, table sizes, file size and
// description of any material file facet reads.
#include <iostream>

#include "app/commands.h"
#include "compress/compress.h"

namespace facet::app {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "describe a material file (.bsdf, .binary, .fbrdf)");
  static std::vector<std::string> files;
  cmd->add_option("files", files, "material files")->required()->check(CLI::ExistingFile);
  cmd->callback([] {
    for (size_t i = 0; i < files.size(); ++i) {
      if (i) std::cout << "\n";
      std::cout << compress::describe_material_file(files[i]);
    }
  });
}

}  // namespace facet::app
