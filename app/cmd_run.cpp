// PLACEHOLDER: `facet run` lands with issue 5; this file is replaced then.
#include "app/commands.h"
#include "brdf/util/error.h"

namespace facet::app {
void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "(not built yet: issue 5)");
  cmd->allow_extras();
  cmd->callback([] { fail("'facet run' is not built yet (issue 5)"); });
}
}  // namespace facet::app
