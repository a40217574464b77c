// Fuzz target: the greenhouse loader (`cafes.greenhouse/1`, polygons checked with CGAL).
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/planner/design/greenhouse.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cafes::fuzz::expect_answer([&] {
    const nlohmann::json doc = cafes::parse_json(text, "greenhouse.json");
    cafes::greenhouse_from_json(cafes::JsonView(doc, "greenhouse.json"));
  });
  return 0;
}
