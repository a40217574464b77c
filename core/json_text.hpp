#pragma once
/// The text of a document as the program writes it: nlohmann's layout, with every
/// floating-point number in the shortest form that reads back to the same double
/// (`std::to_chars`): 0.002877, never 0.0028769999999999998. (nlohmann's own printer,
/// Grisu2, round-trips but is not always shortest.)
#include <string>

#include <nlohmann/json.hpp>

namespace cafes {

std::string json_text(const nlohmann::json& document, int indent);
std::string json_text(const nlohmann::ordered_json& document, int indent);

/// The same for JSON text: every number with a fraction or an exponent (outside strings)
/// rewritten in its shortest form; everything else is kept.
std::string shortest_numbers(const std::string& json);

}  // namespace cafes
