// libFuzzer entry point for one target of fuzz/targets.h, picked at compile time by
// FACET_FUZZ_ENTRY (fuzz/CMakeLists.txt builds one executable per target).
#include "fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return facet::fuzz::FACET_FUZZ_ENTRY(data, size);
}
