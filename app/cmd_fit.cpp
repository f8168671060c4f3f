// PLACEHOLDER: `facet fit` lands with issue 3; this file is replaced then.
#include "app/commands.h"
#include "brdf/util/error.h"

namespace facet::app {
void add_fit_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fit", "(not built yet: issue 3)");
  cmd->allow_extras();
  cmd->callback([] { fail("'facet fit' is not built yet (issue 3)"); });
}
}  // namespace facet::app
