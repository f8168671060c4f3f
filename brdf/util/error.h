// facet's one exception type and a message builder. Library code throws facet::Error with a
// message that names the file, the field or key, and what was expected; the `facet`
// executable prints it as one line and exits non-zero.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace facet {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Concatenate any streamable values into a string: str("file ", path, ": bad size ", n).
template <typename... Args>
std::string str(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}

/// Throw facet::Error built from the arguments.
template <typename... Args>
[[noreturn]] void fail(const Args&... args) {
  throw Error(str(args...));
}

}  // namespace facet
