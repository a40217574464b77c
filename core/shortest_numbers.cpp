#include "cafes/core/shortest_numbers.hpp"

#include <cctype>
#include <charconv>
#include <cstdlib>

namespace cafes {

std::string shortest_numbers(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const char ch = text[i];
    if (ch == '"') {  // a string, escapes included
      std::size_t j = i + 1;
      while (j < n && text[j] != '"') j += text[j] == '\\' ? 2 : 1;
      out.append(text, i, j + 1 - i);
      i = j + 1;
      continue;
    }
    if (ch != '-' && !std::isdigit(static_cast<unsigned char>(ch))) {
      out += ch;
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    bool fractional = false;
    while (j < n && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.' || text[j] == 'e' ||
                     text[j] == 'E' || text[j] == '+' || text[j] == '-')) {
      fractional = fractional || !std::isdigit(static_cast<unsigned char>(text[j]));
      ++j;
    }
    const std::string token = text.substr(i, j - i);
    i = j;
    if (!fractional) {
      out += token;
      continue;
    }
    char buf[40];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, std::strtod(token.c_str(), nullptr));
    std::string shortest(buf, end);
    if (ec != std::errc()) {
      out += token;
      continue;
    }
    // keep it a floating-point literal, as nlohmann writes it (2.0, not 2)
    if (shortest.find_first_of(".e") == std::string::npos) shortest += ".0";
    out += shortest;
  }
  return out;
}

}  // namespace cafes
