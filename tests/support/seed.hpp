#pragma once
// Seeds and case counts of randomized tests: VFIX_SEED and VFIX_COUNT override the defaults,
// so a failure found in a long run can be replayed (VFIX_SEED=123 VFIX_COUNT=1 ...).
#include <cstdint>
#include <cstdlib>
#include <string>

namespace vfix::test {

inline std::uint64_t seed(std::uint64_t fallback = 20181206) {
  if (const char* s = std::getenv("VFIX_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}
/// The case count: VFIX_COUNT if set, else `fallback`.
inline int count(int fallback) {
  if (const char* s = std::getenv("VFIX_COUNT")) return std::atoi(s);
  return fallback;
}

}  // namespace vfix::test
