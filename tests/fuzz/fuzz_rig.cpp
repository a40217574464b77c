// Fuzz target: the rig loader (`cafes.rig/1`), a sag solve on what it accepts, and the
// round trip rig_to_json -> rig_from_json, which must accept every rig it wrote.
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cafes::fuzz::expect_answer([&] {
    const nlohmann::json doc = cafes::parse_json(text, "rig.json");
    const cafes::Rig rig = cafes::rig_from_json(cafes::JsonView(doc, "rig.json"));
    const nlohmann::json back = cafes::rig_to_json(rig);
    cafes::rig_from_json(cafes::JsonView(back, "round trip"));  // an InputError here is a bug
    cafes::solve_sag(rig, {{rig.span_m * 0.3, 1.4}, {rig.span_m * 0.7, 2.0}});
  });
  return 0;
}
