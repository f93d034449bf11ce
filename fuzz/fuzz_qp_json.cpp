// libFuzzer target: QP JSON parsing, round trip and a solve (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return vfix::fuzz::qp_json_one(data, size);
}
