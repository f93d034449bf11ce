#pragma once
// Numbers and vectors as the property runner's reports print them.
#include <sstream>
#include <string>

#include "../../support/numbered.hpp"
#include "vfix/core/types.hpp"

namespace vfix::reliability {

using test::numbered;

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
