// Running the built `facet` executable from the app tests: each call spawns it (no shell)
// with the given arguments in a working folder, captures stdout and stderr in files beside
// it, and returns the exit status with both texts. The executable's path comes from the
// build (FACET_EXECUTABLE, the CMake target's file).
#pragma once

#include <string>
#include <vector>

namespace facet::test {

struct CliResult {
  int status = -1;  ///< exit status; 128 + signal number when it was killed by a signal
  std::string out, err;
};

/// The path of the `facet` executable under test.
std::string facet_executable();

/// Run `facet -q ARGS...` in `cwd` (progress bars off, stdin from /dev/null), with the test's
/// environment plus `extra_env` ("NAME=value" entries, which take precedence).
CliResult run_facet(const std::vector<std::string>& args, const std::string& cwd,
                    const std::vector<std::string>& extra_env = {});

/// The names of the entries of a folder, sorted (to check that a failed command left nothing
/// behind: no output, no temporary).
std::vector<std::string> folder_entries(const std::string& dir);

/// Write `bytes` to `path` as they are (fixtures: truncated files, text posing as images).
void write_bytes(const std::string& path, const std::string& bytes);

}  // namespace facet::test
