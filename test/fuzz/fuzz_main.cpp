// libFuzzer entry for one harness; HMCL_FUZZ_TARGET names it (see harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return hmcl::fuzz::HMCL_FUZZ_TARGET(data, size);
}
