// Fuzz target: `cafes verify SCENARIO SCHEDULE` with the input as the schedule of the
// bundled mixed-mode lab scenario.
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string scenario = cafes::fuzz::bundled("data/scenarios/mixed-mode-lab.json");
  cafes::fuzz::run_cli({"verify", scenario, cafes::fuzz::input_file(data, size), "--quiet", "-o", cafes::fuzz::output_file("out.json")});
  return 0;
}
