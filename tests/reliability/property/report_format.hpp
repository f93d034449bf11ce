#pragma once
// Numbers and vectors as the property runner's reports print them.
#include <sstream>
#include <string>

#include "vfix/core/types.hpp"

namespace vfix::reliability {

/// prefix + number, built with += (GCC 12 warns falsely (-Wrestrict) on "literal" + std::string).
inline std::string numbered(const char* prefix, long long i) {
  std::string s(prefix);
  s += std::to_string(i);
  return s;
}

inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

inline std::string fmt(const Vec3& v) {
  std::ostringstream os;
  os.precision(6);
  os << '[' << v.x() << ',' << v.y() << ',' << v.z() << ']';
  return os.str();
}

}  // namespace vfix::reliability
