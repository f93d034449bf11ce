// libFuzzer target: scenario parsing, fixtures and configuration (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return vfix::fuzz::scenario_one(data, size, VFIX_SOURCE_DIR "/data/scenarios");
}
