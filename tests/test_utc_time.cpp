#include <catch2/catch.hpp>

#include "cafes/core/utc_time.hpp"

using cafes::UtcTime;

TEST_CASE("UtcTime reads the ISO 8601 UTC form and writes it back unchanged", "[utc_time]") {
  const std::string text = GENERATE(as<std::string>{}, "2025-05-01T06:00:00Z", "2024-02-29T23:59:59.5Z",
                                    "2000-02-29T00:00:00.000001Z", "1999-12-31T12:30:45.123456Z");
  std::string why;
  const auto t = UtcTime::parse(text, &why);
  INFO(why);
  REQUIRE(t);
  CHECK(t->str() == text);
  const auto u = UtcTime::parse("2024-02-29T23:59:59.5Z");
  CHECK(u->year == 2024);
  CHECK(u->day == 29);
  CHECK(u->second == 59);
  CHECK(u->microsecond == 500000);
}

TEST_CASE("UtcTime refuses what is not a real UTC instant, saying why", "[utc_time]") {
  const auto [text, reason] = GENERATE(table<std::string, std::string>({
      {"2025-05-01 06:00:00Z", "expected an ISO 8601 UTC time"},
      {"2025-05-01T06:00:00", "expected an ISO 8601 UTC time"},
      {"2025-05-01T06:00:00+02:00", "UTC, ending in Z"},
      {"2025-05-01T06:00:00.1234567Z", "1 to 6 digits"},
      {"2025-05-01T06:00:00.Z", "1 to 6 digits"},
      {"2025-13-01T06:00:00Z", "month 13"},
      {"2023-02-29T06:00:00Z", "day 29 of month 2"},
      {"1900-02-29T06:00:00Z", "day 29 of month 2"},
      {"2025-04-31T06:00:00Z", "day 31 of month 4"},
      {"2025-05-01T24:00:00Z", "time of day"},
      {"2025-05-01T23:59:60Z", "time of day"},
      {"", "expected an ISO 8601 UTC time"},
  }));
  std::string why;
  INFO(text);
  CHECK(!UtcTime::parse(text, &why));
  INFO(why);
  CHECK(why.find(reason) != std::string::npos);
}
