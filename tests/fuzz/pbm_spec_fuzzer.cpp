// libFuzzer target: the pbm spec reader, through the process registry (see spec_fuzzing.hpp).
#include "spec_fuzzing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return millkin::fuzzing::check_spec("pbm", data, size);
}
