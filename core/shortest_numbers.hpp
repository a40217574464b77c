#pragma once
/// Numbers as the program writes them: every floating-point number in the shortest form
/// that reads back to the same double (`std::to_chars`): 0.002877, never
/// 0.0028769999999999998. (nlohmann's own printer, Grisu2, round-trips but is not always
/// shortest.) `json_text` in core/output.hpp writes every document through it.
#include <string>

namespace cafes {

/// `json` with every number that has a fraction or an exponent (outside strings)
/// rewritten in its shortest round-trip form; everything else is kept.
std::string shortest_numbers(const std::string& json);

}  // namespace cafes
