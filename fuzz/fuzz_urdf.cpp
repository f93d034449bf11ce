// libFuzzer target: URDF loading and validation (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return vfix::fuzz::urdf_one(data, size);
}
