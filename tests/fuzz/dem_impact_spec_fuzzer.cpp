// libFuzzer target: the dem-impact spec reader, through the process registry (see spec_fuzzing.hpp).
#include "spec_fuzzing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return millkin::fuzzing::check_spec("dem-impact", data, size);
}
