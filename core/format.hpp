#pragma once
/// Number formatting for messages and human summaries.
#include <string>

namespace cafes {

/// One number through a printf format: fmt("%.2f", 0.12345) == "0.12".
std::string fmt(const char* format, double value);
/// A number in a short readable form (%.6g), for error messages: fmt(0.1) == "0.1".
std::string fmt(double value);
/// A count and its noun, singular or plural: count_of(1, "support") == "1 support",
/// count_of(3, "CAFE") == "3 CAFEs" (plural = singular + "s" unless given).
std::string count_of(long long count, const std::string& singular, const std::string& plural = "");

}  // namespace cafes
