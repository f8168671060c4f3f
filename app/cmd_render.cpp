// PLACEHOLDER: `facet render` lands with issue 4; this file is replaced then.
#include "app/commands.h"
#include "brdf/util/error.h"

namespace facet::app {
void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "(not built yet: issue 4)");
  cmd->allow_extras();
  cmd->callback([] { fail("'facet render' is not built yet (issue 4)"); });
}
}  // namespace facet::app
