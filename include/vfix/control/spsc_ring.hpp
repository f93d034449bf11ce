#pragma once
/// @file
/// A lock-free single-producer, single-consumer ring buffer of fixed capacity: the control
/// thread pushes one telemetry record per cycle, a logger thread pops them. Nothing is lost
/// without being counted: a push into a full ring is refused and counted in dropped().
///
/// Two monotonically increasing counters, head (next to pop) and tail (next to push), each
/// written by one side only; a push publishes its slot with a release store of tail, a pop
/// frees its slot with a release store of head. The capacity is rounded up to a power of two.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace vfix {

template <class T>
class SpscRing {
 public:
  /// Setup (allocates): room for at least `capacity` ≥ 1 records, each slot a copy of
  /// `prototype` (e.g. with VecX members of their final size, so that copying allocates nothing).
  /// @throws std::invalid_argument if capacity is 0 or above 2^32.
  explicit SpscRing(std::size_t capacity, const T& prototype = T{}) {
    if (capacity == 0 || capacity > (std::size_t{1} << 32))
      throw std::invalid_argument("spsc ring: expected a capacity in [1, 2^32], got " + std::to_string(capacity));
    std::size_t size = 1;
    while (size < capacity) size <<= 1;
    mask_ = size - 1;
    slots_ = std::make_unique<T[]>(size);
    for (std::size_t i = 0; i < size; ++i) slots_[i] = prototype;
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer, real-time (when copying a T does not allocate): append a copy of `value`.
  /// Returns false, and counts it in dropped(), if the ring is full.
  bool try_push(const T& value) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) > mask_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[tail & mask_] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer, real-time: move the oldest record into `out`. Returns false if the ring is empty.
  bool try_pop(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    out = slots_[head & mask_];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Number of slots (the requested capacity rounded up to a power of two).
  std::size_t capacity() const noexcept { return mask_ + 1; }
  /// Records refused because the ring was full (any thread).
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// Records pushed so far (any thread; exact on the producer).
  std::uint64_t pushed() const noexcept { return tail_.load(std::memory_order_acquire); }

 private:
  std::unique_ptr<T[]> slots_;
  std::uint64_t mask_ = 0;
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace vfix
