#pragma once
// A counting global operator new for tests of the allocation-free promise.
// In sanitizer builds (VFIX_SANITIZED) the sanitizer owns the allocator and counting is off.
#include <cstddef>

namespace vfix::test {

/// Number of calls to operator new on this thread since the start.
std::size_t allocation_count() noexcept;
/// Whether counting is available in this build.
bool allocation_counting_enabled() noexcept;

/// Counts allocations made during its lifetime.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  std::size_t count() const noexcept { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace vfix::test
