// An LD_PRELOAD shim for the all-or-nothing tests: FACET_KILL_AT_RENAME=N kills the process
// (SIGKILL, as a time limit or an OOM killer would) at its Nth call of rename(), counting from
// 1, before that rename is made. A command's commit is a few renames in microseconds, which a
// kill at a random time almost never lands between; this kills it at each one in turn.
#include <dlfcn.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>

extern "C" int rename(const char* from, const char* to) {
  static std::atomic<int> calls{0};
  static const char* at = std::getenv("FACET_KILL_AT_RENAME");
  if (at && ++calls == std::atoi(at)) ::kill(::getpid(), SIGKILL);
  using Rename = int (*)(const char*, const char*);
  static Rename real = reinterpret_cast<Rename>(::dlsym(RTLD_NEXT, "rename"));
  return real(from, to);
}
