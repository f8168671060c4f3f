// Bytes read from a file, quoted for an error message: escaped so a terminal shows them as they
// are, and cut so one corrupt field cannot flood the message.
#pragma once

#include <string>
#include <string_view>

namespace facet {

/// Text read from a file, fit for a one-line message: in single quotes, bytes a terminal cannot
/// show (control bytes, bytes >= 0x7f, the quote and the backslash) escaped as \xNN (\n, \t, \'
/// and \\ for those), and cut after `max` bytes with the length said: 'abc...' (300 bytes).
inline std::string quoted(std::string_view text, size_t max = 48) {
  static const char* hex = "0123456789abcdef";
  std::string out = "'";
  for (size_t i = 0; i < text.size() && i < max; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\\') out += "\\\\";
    else if (c == '\'') out += "\\'";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c >= 0x7f) {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += char(c);
    }
  }
  out += text.size() > max ? "...' (" + std::to_string(text.size()) + " bytes)" : "'";
  return out;
}

}  // namespace facet
