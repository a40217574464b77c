// Fuzz target: `cafes simulate SCENARIO SCHEDULE` with the input as the schedule of the
// bundled mixed-mode lab scenario.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using cafes::fuzz::output_file;
  static const std::string scenario = cafes::fuzz::bundled("data/scenarios/mixed-mode-lab.json");
  cafes::fuzz::run_cli({"simulate", scenario, cafes::fuzz::input_file(data, size), "--tail", "0.5", "-o",
                        output_file("out.json"), "--csv", output_file("out.csv"), "--svg", output_file("out.svg")});
  return 0;
}
