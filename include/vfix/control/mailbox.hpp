#pragma once
/// @file
/// A lock-free single-producer, single-consumer mailbox in which the latest value wins: the
/// operator-input thread posts, the control thread takes the newest post each cycle. Values
/// are never torn and the consumer never waits, however fast the producer posts.
///
/// A triple buffer: three slots, one owned by the producer (back), one by the consumer
/// (front), and one in the middle, whose index and a "fresh" bit live in one atomic word.
/// post() fills the back slot and exchanges it with the middle; fetch() exchanges the front
/// slot with the middle if the middle is fresh. Each exchange is acq_rel, so the slot's
/// contents written before a post are visible after the fetch that takes it.
///
/// Every post carries the time it was made, so that a consumer can tell how old its input is
/// (the controller's input watchdog), and a sequence number (1, 2, …; 0 = nothing yet).

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace vfix {

/// One post: the value, when it was posted [s], and its sequence number (0: nothing posted).
template <class T>
struct Mail {
  T value{};
  double time_s = 0.0;
  std::uint64_t sequence = 0;
};

template <class T>
class Mailbox {
 public:
  /// Setup: every slot starts as a copy of `prototype` (e.g. a VecX of the final size, so that
  /// posting a value of that size copies without allocating).
  explicit Mailbox(const T& prototype = T{}) {
    for (auto& s : slots_) s.mail.value = prototype;
  }
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  /// Producer, real-time (when copying a T does not allocate): publish `value`, posted at
  /// `time_s` [s]; an unread earlier post is replaced.
  void post(const T& value, double time_s) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    Mail<T>& m = slots_[back_].mail;
    m.value = value;
    m.time_s = time_s;
    m.sequence = ++posted_;
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }

  /// Consumer, real-time: take the newest post if one arrived since the last fetch. Returns
  /// true if latest() changed.
  bool fetch() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }

  /// Consumer: the newest post taken by fetch() (sequence 0 before the first).
  const Mail<T>& latest() const noexcept { return slots_[front_].mail; }

 private:
  static constexpr unsigned kIndex = 3;  // slot index bits of middle_
  static constexpr unsigned kFresh = 4;  // the middle slot holds a post not yet fetched

  // One cache line per slot and per side, so that the two threads do not share lines.
  struct alignas(64) Slot {
    Mail<T> mail;
  };
  std::array<Slot, 3> slots_;
  alignas(64) std::atomic<unsigned> middle_{1};
  alignas(64) unsigned back_ = 0;   // producer only
  std::uint64_t posted_ = 0;        // producer only
  alignas(64) unsigned front_ = 2;  // consumer only
};

}  // namespace vfix
