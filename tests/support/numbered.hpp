#pragma once
// Names with a number, for generated joints, links, fixtures and dump files.
#include <string>

namespace vfix::test {

/// prefix + number, built with += (GCC 12 warns falsely (-Wrestrict) on "literal" + std::string).
inline std::string numbered(const char* prefix, long long i) {
  std::string s(prefix);
  s += std::to_string(i);
  return s;
}

}  // namespace vfix::test
