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

/// A JSON library's message without its exception's name: nlohmann::json's what() begins
/// "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error while
/// parsing value - ", a type name a user cannot act on; what follows it says what was found.
inline std::string json_message(const std::string& what) {
  std::string m = what;
  if (m.rfind("[json.exception.", 0) == 0) {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  for (const char* lead : {"syntax error while parsing value - ", "syntax error while parsing object key - ",
                           "syntax error while parsing object separator - ", "syntax error while parsing object - ",
                           "syntax error while parsing array - "}) {
    const size_t at = m.find(lead);
    if (at != std::string::npos) m.erase(at, std::string(lead).size());
  }
  return m;
}

/// Throw facet::Error built from the arguments.
template <typename... Args>
[[noreturn]] void fail(const Args&... args) {
  throw Error(str(args...));
}

}  // namespace facet
