#pragma once
/// "Did you mean ...?": the nearest of a set of names to a misspelt one, for messages
/// about unknown JSON keys, subcommands and options.
#include <optional>
#include <string>
#include <vector>

namespace cafes {

/// Optimal-string-alignment distance (insertions, deletions, substitutions and swaps of
/// two neighbouring characters each cost 1), case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The candidate nearest to `word` when it is near enough to be a plausible misspelling
/// (distance ≤ max(1, min(3, longer length / 3)), a dropped unit suffix such as "span"
/// for "span_m" counting as one edit; ties go to the earlier candidate), or nullopt.
/// `word` itself is never suggested.
std::optional<std::string> closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace cafes
