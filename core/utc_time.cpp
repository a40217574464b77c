#include "cafes/core/utc_time.hpp"

#include <cctype>
#include <cstdio>

namespace cafes {

namespace {

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int y, int m) {
  static const int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && leap(y) ? 29 : days[m - 1];
}

/// The n digits at text[at...] as a number, or -1.
int digits(const std::string& text, std::size_t at, std::size_t n) {
  if (at + n > text.size()) return -1;
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return -1;
    v = 10 * v + (text[i] - '0');
  }
  return v;
}

std::optional<UtcTime> fail(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return std::nullopt;
}

}  // namespace

std::optional<UtcTime> UtcTime::parse(const std::string& s, std::string* why) {
  const std::string form = "expected an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SS[.ffffff]Z, got \"" + s + "\"";
  UtcTime t;
  t.year = digits(s, 0, 4);
  t.month = digits(s, 5, 2);
  t.day = digits(s, 8, 2);
  t.hour = digits(s, 11, 2);
  t.minute = digits(s, 14, 2);
  t.second = digits(s, 17, 2);
  if (s.size() < 20 || s[4] != '-' || s[7] != '-' || s[10] != 'T' || s[13] != ':' || s[16] != ':' || t.year < 0 ||
      t.month < 0 || t.day < 0 || t.hour < 0 || t.minute < 0 || t.second < 0) {
    return fail(why, form);
  }
  std::size_t at = 19;
  if (s[at] == '.') {
    std::size_t n = 0;
    while (at + 1 + n < s.size() && std::isdigit(static_cast<unsigned char>(s[at + 1 + n]))) ++n;
    if (n == 0 || n > 6) return fail(why, form + " (1 to 6 digits after the decimal point)");
    t.fraction_digits = static_cast<int>(n);
    t.microsecond = digits(s, at + 1, n);
    for (std::size_t i = n; i < 6; ++i) t.microsecond *= 10;
    at += 1 + n;
  }
  if (at + 1 != s.size() || s[at] != 'Z') {
    if (at < s.size() && (s[at] == '+' || s[at] == '-')) return fail(why, form + " (give the time in UTC, ending in Z)");
    return fail(why, form);
  }
  if (t.month < 1 || t.month > 12) return fail(why, "month " + std::to_string(t.month) + " in \"" + s + "\"");
  if (t.day < 1 || t.day > days_in_month(t.year, t.month)) {
    return fail(why, "day " + std::to_string(t.day) + " of month " + std::to_string(t.month) + " in \"" + s + "\"");
  }
  if (t.hour > 23 || t.minute > 59 || t.second > 59) return fail(why, "time of day out of range in \"" + s + "\"");
  return t;
}

std::string UtcTime::str() const {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d", year, month, day, hour, minute, second);
  std::string out = buf;
  if (fraction_digits > 0) {
    std::snprintf(buf, sizeof buf, "%06d", microsecond);
    out += '.';
    out.append(buf, static_cast<std::size_t>(fraction_digits));
  }
  return out + "Z";
}

}  // namespace cafes
