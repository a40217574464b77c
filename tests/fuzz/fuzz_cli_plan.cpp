// Fuzz target: `cafes plan SCENARIO` (short time limit) with the input as the scenario.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cafes::fuzz::run_cli({"plan", cafes::fuzz::input_file(data, size, "scenarios/input.json"), "--time-limit", "0.2",
                        "--quiet", "-o", cafes::fuzz::output_file("out.json"), "--svg", cafes::fuzz::output_file("out.svg")});
  return 0;
}
