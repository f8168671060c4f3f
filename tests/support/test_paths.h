// Paths for tests: the source tree (scenes, data) and a fresh scratch directory per test.
#pragma once

#include <string>

namespace facet::test {
std::string source_dir();
std::string binary_dir();
/// A new empty directory under the build tree's test scratch area, named after `name`.
std::string scratch_dir(const std::string& name);
}  // namespace facet::test
