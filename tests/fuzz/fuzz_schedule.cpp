// Fuzz target: the schedule loader (`cafes.schedule/1`) and the round trip
// schedule_to_json -> schedule_from_json, which must accept every schedule it wrote.
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/motion/schedule.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cafes::fuzz::expect_answer([&] {
    const nlohmann::json doc = cafes::parse_json(text, "schedule.json");
    const cafes::Schedule s = cafes::schedule_from_json(cafes::JsonView(doc, "schedule.json"));
    const nlohmann::json back = cafes::schedule_to_json(s);
    cafes::schedule_from_json(cafes::JsonView(back, "round trip"));
  });
  return 0;
}
