#pragma once
/// An absolute UTC instant in the one ISO 8601 form the documents use:
/// `YYYY-MM-DDTHH:MM:SS[.ffffff]Z` (1 to 6 fraction digits, `Z` for UTC, no other offset).
#include <optional>
#include <string>

namespace cafes {

struct UtcTime {
  int year = 1970, month = 1, day = 1;     ///< calendar date (proleptic Gregorian)
  int hour = 0, minute = 0, second = 0;    ///< 0–23, 0–59, 0–59 (no leap second)
  int microsecond = 0;                     ///< 0–999999
  int fraction_digits = 0;                 ///< as written (0 = none)

  /// Parses `text`; nullopt with the reason in `why` when it is not of the form above or
  /// not a real date and time.
  static std::optional<UtcTime> parse(const std::string& text, std::string* why = nullptr);
  /// The text form (the fraction with as many digits as it was written with).
  std::string str() const;
};

}  // namespace cafes
