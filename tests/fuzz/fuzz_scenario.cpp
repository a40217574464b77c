// Fuzz target: the scenario loader (`cafes.scenario/1`, with its rig inline or by a path
// such as "../rigs/epfl-1.5m.json").
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cafes::fuzz::input_file(data, size, "scenarios/input.json");
  cafes::fuzz::expect_answer([&] { cafes::load_scenario_file(path); });
  return 0;
}
