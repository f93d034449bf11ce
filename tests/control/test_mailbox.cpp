// The latest-value mailbox: semantics on one thread, and a producer and a consumer thread over
// 10^6 posts: every value the consumer sees is whole (never torn), newer than the previous
// one, and the last post always arrives.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <thread>

#include "support/seed.hpp"
#include "vfix/control/mailbox.hpp"

using namespace vfix;

namespace {
// A value that is torn if its words disagree: every word is the post's number.
struct Words {
  std::array<std::uint64_t, 16> w{};
  static Words of(std::uint64_t k) {
    Words v;
    v.w.fill(k);
    return v;
  }
  bool whole() const {
    for (auto x : w)
      if (x != w[0]) return false;
    return true;
  }
};
}  // namespace

TEST_CASE("mailbox: nothing before the first post, then the latest post wins") {
  Mailbox<Words> box;
  CHECK_FALSE(box.fetch());
  CHECK(box.latest().sequence == 0);
  box.post(Words::of(7), 0.5);
  REQUIRE(box.fetch());
  CHECK(box.latest().value.w[0] == 7);
  CHECK(box.latest().time_s == 0.5);
  CHECK(box.latest().sequence == 1);
  CHECK_FALSE(box.fetch());  // nothing new: latest() stays
  CHECK(box.latest().value.w[0] == 7);
  for (std::uint64_t k = 10; k < 15; ++k) box.post(Words::of(k), 0.1 * static_cast<double>(k));
  REQUIRE(box.fetch());
  CHECK(box.latest().value.w[0] == 14);
  CHECK(box.latest().time_s == Approx(1.4));
  CHECK(box.latest().sequence == 6);
  CHECK_FALSE(box.fetch());
}

TEST_CASE("mailbox: a producer and a consumer thread, 10^6 posts, never torn, never older") {
  const auto posts = static_cast<std::uint64_t>(vfix::test::count(1'000'000));
  Mailbox<Words> box;
  std::thread producer([&] {
    for (std::uint64_t k = 1; k <= posts; ++k) box.post(Words::of(k), static_cast<double>(k));
  });
  std::uint64_t last = 0, fetched = 0, torn = 0, older = 0, mismatched = 0;
  while (last < posts) {
    if (!box.fetch()) continue;
    const Mail<Words>& m = box.latest();
    ++fetched;
    if (!m.value.whole()) ++torn;
    if (m.value.w[0] <= last) ++older;
    if (m.sequence != m.value.w[0] || m.time_s != static_cast<double>(m.sequence)) ++mismatched;
    last = m.value.w[0];
  }
  producer.join();
  CHECK(torn == 0);
  CHECK(older == 0);
  CHECK(mismatched == 0);
  CHECK(last == posts);
  CHECK(fetched >= 1);
  CHECK_FALSE(box.fetch());
}
