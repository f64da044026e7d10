#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "base/utc_time.hpp"

using traverse::base::days_from_civil;
using traverse::base::format_iso8601_utc;
using traverse::base::parse_iso8601_utc;

TEST(UtcTime, DaysFromCivilKnownDates) {
  EXPECT_EQ(days_from_civil(1970, 1, 1), 0);
  EXPECT_EQ(days_from_civil(1969, 12, 31), -1);
  EXPECT_EQ(days_from_civil(2000, 3, 1), 11017);  // 2000-02-29 exists: 951782400 / 86400 + 1
  EXPECT_EQ(days_from_civil(2000, 2, 29), 11016);
}

TEST(UtcTime, ParsesZuluOffsetsAndFractions) {
  EXPECT_EQ(parse_iso8601_utc("2026-11-20T09:30:00Z"), 1795167000.0);
  EXPECT_EQ(parse_iso8601_utc("2026-11-20T11:30:00.25+02:00"), 1795167000.25);
  EXPECT_EQ(parse_iso8601_utc("2026-11-20T08:00:00.25-0130"), 1795167000.25);
  EXPECT_EQ(parse_iso8601_utc("2000-02-29T00:00:00z"), 951782400.0);
  EXPECT_EQ(parse_iso8601_utc("1969-12-31T23:59:59Z"), -1.0);
}

TEST(UtcTime, RejectsWithTheReason) {
  auto message = [](const char* text) {
    try {
      parse_iso8601_utc(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("2026-11-20T09:30:00"),
            "expected a UTC offset (Z, +hh:mm or -hh:mm) at character 20, found the end");
  EXPECT_EQ(message("2026-02-30T09:30:00Z"), "day 30 is out of range 1-28");
  EXPECT_EQ(message("2026-11-20 09:30:00Z"), "expected 'T' between date and time at character 11");
  EXPECT_EQ(message("2026-11-20T25:30:00Z"), "hour 25 is out of range 0-23");
  EXPECT_EQ(message("26-11-20T09:30:00Z"), "expected 4 digits of the year at character 1");
  EXPECT_EQ(message("2026-11-20T09:30:00.Z"),
            "expected digits after the decimal mark at character 21");
  EXPECT_EQ(message("2026-11-20T09:30:00Zjunk"),
            "unexpected characters after the UTC offset at character 21");
}

TEST(UtcTime, FormatsShortestTextThatRoundTrips) {
  EXPECT_EQ(format_iso8601_utc(1795167000.0), "2026-11-20T09:30:00Z");
  EXPECT_EQ(format_iso8601_utc(1795167000.25), "2026-11-20T09:30:00.25Z");
  EXPECT_EQ(format_iso8601_utc(-1.0), "1969-12-31T23:59:59Z");
  EXPECT_EQ(format_iso8601_utc(1795167000.1), "2026-11-20T09:30:00.1Z");
  for (double t : {1686729677.0367, 1795167000.1, 0.001, 1e9 + 1.0 / 3, -0.5, 951782399.999999}) {
    const std::string text = format_iso8601_utc(t);
    EXPECT_EQ(parse_iso8601_utc(text), t) << text;
  }
  EXPECT_THROW(format_iso8601_utc(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_EQ(format_iso8601_utc(-62167219200.0), "0000-01-01T00:00:00Z");
  EXPECT_EQ(format_iso8601_utc(253402300799.5), "9999-12-31T23:59:59.5Z");
  EXPECT_THROW(format_iso8601_utc(1e300), std::invalid_argument);
}

TEST(UtcTime, StrictAcceptsADecimalComma) {
  EXPECT_EQ(parse_iso8601_utc("2026-11-20T09:30:00,25Z"), 1795167000.25);
  EXPECT_EQ(parse_iso8601_utc("2026-11-20T09:30:00.000000001Z"), 1795167000.0 + 1e-9);
}

TEST(UtcTime, LenientTakesWhatAQueryFilterMaySay) {
  using traverse::base::parse_iso8601_lenient;
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20"), 1795132800.0);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20T09:30"), 1795167000.0);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20 09:30:00"), 1795167000.0);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20t09:30:00.25"), 1795167000.25);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20T11:30+02:00"), 1795167000.0);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20T08:00:00.25-0130"), 1795167000.25);
  EXPECT_EQ(parse_iso8601_lenient("2026-11-20T09:30:00z"), 1795167000.0);
  for (double t : {1686729677.0367, 1795167000.1, 0.001, -0.5}) {
    const std::string text = format_iso8601_utc(t);
    EXPECT_EQ(parse_iso8601_lenient(text), t) << text;
  }
}

TEST(UtcTime, LenientRefusesTheRest) {
  using traverse::base::parse_iso8601_lenient;
  for (const char* bad : {"", "2026-11", "2026-11-20Z", "2026-11-20T", "2026-11-20T09",
                          "2026-11-20T09:30.5", "2026-11-20T09:30:00.", "2026-11-20T09:30:00,5",
                          "2026-11-20T09:30:00+02", "2026-11-20T09:30:00+24:00", "2026-11-20T24:00",
                          "2026-02-29", "2026-11-20T09:30:00Zx", "2026-11-20_09:30"})
    EXPECT_FALSE(parse_iso8601_lenient(bad)) << bad;
  EXPECT_TRUE(parse_iso8601_lenient("2024-02-29"));
}
