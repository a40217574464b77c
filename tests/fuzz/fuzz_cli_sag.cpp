// Fuzz target: `cafes sag RIG --at 0.5,1.2` with the input as the rig.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cafes::fuzz::run_cli({"sag", cafes::fuzz::input_file(data, size), "--at", "0.5,1.2", "-o", cafes::fuzz::output_file("out.json")});
  return 0;
}
