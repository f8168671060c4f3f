// PLACEHOLDER: `facet compare` lands with issue 5; this file is replaced then.
#include "app/commands.h"
#include "brdf/util/error.h"

namespace facet::app {
void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "(not built yet: issue 5)");
  cmd->allow_extras();
  cmd->callback([] { fail("'facet compare' is not built yet (issue 5)"); });
}
}  // namespace facet::app
