#pragma once
/// @file
/// Error messages are one line: text quoted into them from a user's file (a key, a value) has
/// its control characters escaped. Used by every reader of the library.
#include <string>

namespace vfix::detail {

/// s with newline, carriage return and tab written as \n, \r, \t and other control characters
/// as '?'.
inline std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (static_cast<unsigned char>(c) < 0x20)
      out += '?';
    else
      out += c;
  }
  return out;
}

}  // namespace vfix::detail
