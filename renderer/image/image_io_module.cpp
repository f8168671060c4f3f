// Loading the image module (see image_io_module.h). It is looked for, in order:
//   1. $FACET_IMAGE_IO_MODULE, if set (a path to the module file itself);
//   2. beside the running executable (/proc/self/exe's folder): build/bin/ for `facet` and the
//      benchmarks, and where an installation puts both;
//   3. in ../bin/ of that folder: the build tree's test executables (build/tests/) use the
//      module of build/bin/.
// With FACET_IMAGE_IO_STATIC (the fuzz build) the module is linked in and nothing is loaded.
#include "renderer/image/image_io_module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "brdf/util/error.h"

namespace facet::render::image_io {

namespace {

#ifndef FACET_IMAGE_IO_STATIC
std::vector<std::string> candidate_paths() {
  if (const char* env = std::getenv("FACET_IMAGE_IO_MODULE"); env && *env) return {env};
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {kModuleFileName};  // no /proc: the dynamic linker's own search
  std::filesystem::path dir = exe.parent_path();
  return {(dir / kModuleFileName).string(), (dir.parent_path() / "bin" / kModuleFileName).string()};
}

const Module* load(std::string& error) {
  std::string tried;
  for (const std::string& path : candidate_paths()) {
    // RTLD_LOCAL: OpenImageIO's symbols stay the module's own.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* e = dlerror();
      tried += str(tried.empty() ? "" : "; ", path, " (", e ? e : "not loadable", ")");
      continue;
    }
    using Entry = const Module* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "facet_image_io_module"));
    if (!entry) {
      tried += str(tried.empty() ? "" : "; ", path, " (no symbol facet_image_io_module)");
      dlclose(handle);
      continue;
    }
    const Module* m = entry();
    if (!m || m->abi_version != kAbiVersion) {
      tried += str(tried.empty() ? "" : "; ", path, " (interface version ", m ? m->abi_version : 0, ", expected ",
                   kAbiVersion, ": a stale build)");
      dlclose(handle);
      continue;
    }
    return m;  // kept loaded for the life of the process
  }
  error = str("cannot load facet's image module ", kModuleFileName, " (OpenImageIO), needed to read or write images: ",
              tried, ". Build the target facet_image_io, or set FACET_IMAGE_IO_MODULE to its path");
  return nullptr;
}
#endif

}  // namespace

const Module& module() {
#ifdef FACET_IMAGE_IO_STATIC
  return *facet_image_io_module();
#else
  static std::once_flag once;
  static const Module* loaded = nullptr;
  static std::string error;
  std::call_once(once, [] { loaded = load(error); });
  if (!loaded) fail(error);
  return *loaded;
#endif
}

}  // namespace facet::render::image_io
