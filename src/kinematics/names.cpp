// Name rules and message escaping shared by RobotModel and the URDF loader.
#include "vfix/kinematics/names.hpp"

#include <cstdint>
#include <cstdio>

namespace vfix {
namespace {

/// Length of the well-formed UTF-8 sequence (RFC 3629: no overlong forms, no surrogates,
/// nothing above U+10FFFF) starting at text[i], and its code point; length 0 if ill-formed.
struct Utf8 {
  std::size_t length = 0;
  std::uint32_t code = 0;
};

Utf8 decode(std::string_view text, std::size_t i) noexcept {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  if (b0 < 0x80) return {1, b0};
  std::size_t n = 0;
  std::uint32_t code = 0, min = 0;
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2, code = b0 & 0x1Fu, min = 0x80;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3, code = b0 & 0x0Fu, min = 0x800;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4, code = b0 & 0x07u, min = 0x10000;
  } else {
    return {};
  }
  if (i + n > text.size()) return {};
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return {};
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return {};
  return {n, code};
}

bool is_control(std::uint32_t code) noexcept { return code < 0x20 || (code >= 0x7F && code <= 0x9F); }

void append_hex(std::string& out, unsigned char byte) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "\\x%02x", byte);
  out += hex;
}

}  // namespace

std::string_view name_problem(std::string_view name) noexcept {
  if (name.empty()) return "is empty";
  for (std::size_t i = 0; i < name.size();) {
    const Utf8 u = decode(name, i);
    if (u.length == 0) return "is not valid UTF-8";
    if (is_control(u.code)) return "holds a control character";
    i += u.length;
  }
  return {};
}

std::string escape_for_message(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const Utf8 u = decode(text, i);
    if (u.length == 0) {
      append_hex(out, static_cast<unsigned char>(text[i]));
      ++i;
      continue;
    }
    if (u.code == '\n') {
      out += "\\n";
    } else if (u.code == '\r') {
      out += "\\r";
    } else if (u.code == '\t') {
      out += "\\t";
    } else if (is_control(u.code)) {
      for (std::size_t k = 0; k < u.length; ++k) append_hex(out, static_cast<unsigned char>(text[i + k]));
    } else {
      out.append(text.substr(i, u.length));
    }
    i += u.length;
  }
  return out;
}

}  // namespace vfix
