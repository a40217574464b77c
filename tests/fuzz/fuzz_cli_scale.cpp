// Fuzz target: `cafes scale RIG` (a small study) with the input as the rig.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cafes::fuzz::run_cli({"scale", cafes::fuzz::input_file(data, size), "--spans", "2,10", "--cafes", "1,3",
                        "--pretensions", "200:1000:400", "-o", cafes::fuzz::output_file("out.json"), "--svg", cafes::fuzz::output_file("out.svg")});
  return 0;
}
