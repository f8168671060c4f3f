// PLACEHOLDER: `facet measure` lands with issue 2; this file is replaced then.
#include "app/commands.h"
#include "brdf/util/error.h"

namespace facet::app {
void add_measure_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("measure", "(not built yet: issue 2)");
  cmd->allow_extras();
  cmd->callback([] { fail("'facet measure' is not built yet (issue 2)"); });
}
}  // namespace facet::app
