// Fuzz target: the house task list loader (`cafes.house-tasks/1`, what `cafes plan-house`
// reads), with its greenhouse and design inline or by path ("../greenhouses/...",
// "../designs/..." resolve to the bundled ones).
#include <string>

#include "cafes/planner/house/house_tasks.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = cafes::fuzz::input_file(data, size, "houses/input.json");
  cafes::fuzz::expect_answer([&] { cafes::load_house_tasks_file(path); });
  return 0;
}
