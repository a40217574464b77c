#include "cafes/core/spelling.hpp"

#include <algorithm>
#include <cctype>

namespace cafes {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  // three rows of the dynamic programme: i-2, i-1, i
  std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        cur[j] = std::min(cur[j], prev2[j - 2] + 1);
      }
    }
    std::swap(prev2, prev);
    std::swap(prev, cur);
  }
  return prev[m];
}

std::optional<std::string> closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_d = 0;
  for (const std::string& c : candidates) {
    if (c == word) continue;
    // a dropped unit suffix ("span" for "span_m") counts as one edit
    const bool dropped_suffix = word.size() >= 2 && c.size() > word.size() + 1 &&
                                c.compare(0, word.size(), word) == 0 && c[word.size()] == '_';
    const std::size_t longer = std::max(word.size(), c.size());
    const std::size_t limit = std::max<std::size_t>(1, std::min<std::size_t>(3, longer / 3));
    // a name far longer or shorter cannot be near: skip the quadratic work
    const std::size_t diff = word.size() > c.size() ? word.size() - c.size() : c.size() - word.size();
    if (diff > limit && !dropped_suffix) continue;
    const std::size_t d = dropped_suffix ? 1 : edit_distance(word, c);
    // (and never all of a name: "a" is no misspelling of "b")
    if (d <= limit && d < std::min(word.size(), c.size()) && (!best || d < best_d)) best = c, best_d = d;
  }
  return best;
}

}  // namespace cafes
