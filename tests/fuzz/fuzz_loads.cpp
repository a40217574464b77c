// Fuzz target: the load-case loader (`cafes.loads/1`) and the sag analysis of what it
// accepts on the bundled 40 m greenhouse rig (what `cafes sag RIG --loads FILE` does).
#include <string>

#include "cafes/core/json_view.hpp"
#include "cafes/models/rig.hpp"
#include "cafes/models/sag_report.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cafes::Rig rig = cafes::load_rig_file(cafes::fuzz::bundled("data/rigs/greenhouse-40m.json"));
  const std::string text(reinterpret_cast<const char*>(data), size);
  cafes::fuzz::expect_answer([&] {
    const nlohmann::json doc = cafes::parse_json(text, "loads.json");
    cafes::analyse_sag(rig, cafes::load_case_from_json(cafes::JsonView(doc, "loads.json")));
  });
  return 0;
}
