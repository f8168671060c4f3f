// Test paths (see test_paths.h).
#include "support/test_paths.h"

#include <filesystem>
#include <unistd.h>

namespace facet::test {
std::string source_dir() { return FACET_SOURCE_DIR; }
std::string binary_dir() { return FACET_BINARY_DIR; }
std::string scratch_dir(const std::string& name) {
  namespace fs = std::filesystem;
  fs::path p = fs::path(FACET_BINARY_DIR) / "test-scratch" / (name + "-" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}
}  // namespace facet::test
