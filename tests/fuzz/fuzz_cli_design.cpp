// Fuzz target: `cafes design GREENHOUSE` with the input as the greenhouse.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using cafes::fuzz::output_file;
  cafes::fuzz::run_cli({"design", cafes::fuzz::input_file(data, size), "--quiet", "-o", output_file("out.json"),
                        "--svg", output_file("out.svg")});
  return 0;
}
