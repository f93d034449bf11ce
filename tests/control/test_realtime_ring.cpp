// The SPSC telemetry ring: order, capacity, counted drops on one thread; and a producer and a
// consumer thread over 10^6 records: every record arrives once, in order, whole.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <thread>

#include "support/seed.hpp"
#include "vfix/control/spsc_ring.hpp"
#include "vfix/core/types.hpp"

using namespace vfix;

namespace {
struct Record {
  std::uint64_t index = 0;
  std::array<std::uint64_t, 7> copy{};  // each = index: a torn record shows
  static Record of(std::uint64_t k) {
    Record r;
    r.index = k;
    r.copy.fill(k);
    return r;
  }
};
}  // namespace

TEST_CASE("spsc ring: first in first out, a full ring refuses and counts") {
  CHECK_THROWS_WITH(SpscRing<Record>(0), Catch::Contains("capacity"));
  SpscRing<Record> ring(5);
  CHECK(ring.capacity() == 8);
  Record out;
  CHECK_FALSE(ring.try_pop(out));
  for (std::uint64_t k = 0; k < 8; ++k) REQUIRE(ring.try_push(Record::of(k)));
  CHECK_FALSE(ring.try_push(Record::of(99)));
  CHECK(ring.dropped() == 1);
  for (std::uint64_t k = 0; k < 3; ++k) {
    REQUIRE(ring.try_pop(out));
    CHECK(out.index == k);
  }
  for (std::uint64_t k = 8; k < 11; ++k) REQUIRE(ring.try_push(Record::of(k)));  // wraps around
  for (std::uint64_t k = 3; k < 11; ++k) {
    REQUIRE(ring.try_pop(out));
    CHECK(out.index == k);
  }
  CHECK_FALSE(ring.try_pop(out));
  CHECK(ring.pushed() == 11);
  CHECK(ring.dropped() == 1);
}

TEST_CASE("spsc ring: slots keep the prototype's size, so pushing a VecX of that size is a copy") {
  SpscRing<VecX> ring(2, VecX::Zero(4));
  VecX v(4);
  v << 1, 2, 3, 4;
  REQUIRE(ring.try_push(v));
  VecX out = VecX::Zero(4);
  REQUIRE(ring.try_pop(out));
  CHECK(out == v);
}

TEST_CASE("spsc ring: a producer and a consumer thread, 10^6 records, none lost, in order") {
  const auto records = static_cast<std::uint64_t>(vfix::test::count(1'000'000));
  SpscRing<Record> ring(1024);
  std::uint64_t refused = 0;  // producer only: full-ring retries
  std::thread producer([&] {
    for (std::uint64_t k = 0; k < records; ++k)
      while (!ring.try_push(Record::of(k))) ++refused;
  });
  std::uint64_t next = 0, out_of_order = 0, torn = 0;
  Record r;
  while (next < records) {
    if (!ring.try_pop(r)) continue;
    if (r.index != next) ++out_of_order;
    for (auto c : r.copy)
      if (c != r.index) ++torn;
    next = r.index + 1;
  }
  producer.join();
  CHECK(out_of_order == 0);
  CHECK(torn == 0);
  CHECK(next == records);
  CHECK_FALSE(ring.try_pop(r));
  CHECK(ring.pushed() == records);
  CHECK(ring.dropped() == refused);  // every refusal counted, none lost silently
}
