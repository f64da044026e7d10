#include <gtest/gtest.h>

#include "api/parse_error.hpp"

using traverse::api::line_of_offset;
using traverse::api::ParseError;
using traverse::api::quote_excerpt;

TEST(ParseError, JsonPathMessage) {
  const ParseError e({1, "", "streams.accelerometer.x[1234]", 99},
                     "expected a number, found a string");
  EXPECT_STREQ(e.what(),
               "line 1, streams.accelerometer.x[1234]: expected a number, found a string");
  EXPECT_EQ(e.where.line, 1u);
  EXPECT_EQ(e.where.byte_offset, 99u);
  EXPECT_EQ(e.detail, "expected a number, found a string");
}

TEST(ParseError, TextRecordMessage) {
  const ParseError e({5812, "GYRO", "field 4 (Gyr_Y)", std::nullopt},
                     "expected a number, found \"abc\"");
  EXPECT_STREQ(e.what(), "line 5812 (GYRO): field 4 (Gyr_Y): expected a number, found \"abc\"");
}

TEST(ParseError, PartsMayBeAbsent) {
  EXPECT_STREQ(ParseError({}, "no ACCE records").what(), "no ACCE records");
  EXPECT_STREQ(ParseError({0, "", "streams.gyroscope", {}}, "t has 3 values, x has 2").what(),
               "streams.gyroscope: t has 3 values, x has 2");
  EXPECT_STREQ(ParseError({7, "", "", {}}, "bad").what(), "line 7: bad");
}

TEST(ParseError, LineOfOffset) {
  const std::string_view text = "ab\ncd\n\nef";
  EXPECT_EQ(line_of_offset(text, 0), 1u);
  EXPECT_EQ(line_of_offset(text, 2), 1u);  // the '\n' itself still ends line 1
  EXPECT_EQ(line_of_offset(text, 3), 2u);
  EXPECT_EQ(line_of_offset(text, 7), 4u);
  EXPECT_EQ(line_of_offset(text, 100), 4u);
}

TEST(ParseError, QuoteExcerptEscapesAndCuts) {
  EXPECT_EQ(quote_excerpt("abc"), "\"abc\"");
  EXPECT_EQ(quote_excerpt("a\"b\x01"), "\"a\\\"b\\x01\"");
  EXPECT_EQ(quote_excerpt("abcdef", 3), "\"abc\"...");
}
