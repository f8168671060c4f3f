// Helpers shared by the subcommands (see commands.h).
#include <cstdio>

#include "app/commands.h"
#include "renderer/render.h"

namespace facet::app {

int capped_threads(int requested, const char* option) {
  if (requested <= 0) return requested;
  int cores = render::thread_count(0);
  if (requested <= cores) return requested;
  std::fprintf(stderr, "facet: %s %d is more than this machine's %d cores; using %d\n", option, requested, cores, cores);
  return cores;
}

}  // namespace facet::app
