// Replays every fuzz seed-corpus file and every regression input found by fuzzing
// (fuzz/corpus/<target>/, fuzz/regressions/<target>/) through the fuzz targets' bodies, in the
// ordinary test build (and under the sanitizers in the sanitize build). A target that throws
// anything but std::invalid_argument, or breaks an invariant, fails this test (abort).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "../../fuzz/fuzz_targets.hpp"
#include "reliability_helpers.hpp"

namespace {

std::vector<std::filesystem::path> inputs(const std::string& target) {
  std::vector<std::filesystem::path> files;
  for (const char* dir : {"fuzz/corpus/", "fuzz/regressions/"}) {
    const std::filesystem::path d = vfix::rel_test::source_path(dir + target);
    if (!std::filesystem::is_directory(d)) continue;
    for (const auto& e : std::filesystem::directory_iterator(d))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

template <class F>
int replay(const std::string& target, F&& one) {
  int count = 0;
  for (const auto& p : inputs(target)) {
    INFO(p.string());
    const std::string bytes = vfix::rel_test::read_text(p);
    CHECK(one(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()) == 0);
    ++count;
  }
  return count;
}

}  // namespace

TEST_CASE("fuzz corpus replay: URDF") {
  CHECK(replay("urdf", [](const std::uint8_t* d, std::size_t n) { return vfix::fuzz::urdf_one(d, n); }) >= 3);
}

TEST_CASE("fuzz corpus replay: scenario") {
  const std::string dir = vfix::rel_test::source_path("data/scenarios");
  CHECK(replay("scenario", [&](const std::uint8_t* d, std::size_t n) { return vfix::fuzz::scenario_one(d, n, dir); }) >=
        3);
}

TEST_CASE("fuzz corpus replay: QP JSON") {
  CHECK(replay("qp_json", [](const std::uint8_t* d, std::size_t n) { return vfix::fuzz::qp_json_one(d, n); }) >= 3);
}
