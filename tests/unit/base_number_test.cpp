#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "base/number.hpp"

using namespace traverse::base;

TEST(Number, FromCharsDialectNeedsTheWholeText) {
  EXPECT_EQ(parse_double("1.5"), 1.5);
  EXPECT_EQ(parse_double("-2e3"), -2000.0);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double("1.5 "));
  EXPECT_FALSE(parse_double(" 1.5"));
  EXPECT_FALSE(parse_double("+1.5"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("0x10"));   // reads "0", then 'x' is left over
  EXPECT_FALSE(parse_double("1e999"));  // out of range
}

TEST(Number, FromCharsDialectTakesInfAndNanUnlessFiniteIsAsked) {
  EXPECT_TRUE(std::isinf(*parse_double("inf")));
  EXPECT_TRUE(std::isnan(*parse_double("nan")));
  EXPECT_FALSE(parse_finite("inf"));
  EXPECT_FALSE(parse_finite("-inf"));
  EXPECT_FALSE(parse_finite("nan"));
  EXPECT_EQ(parse_finite("0.25"), 0.25);
}

TEST(Number, StodDialectAsTheCommandLineReadsIt) {
  EXPECT_EQ(parse_double_stod("1.5"), 1.5);
  EXPECT_EQ(parse_double_stod(" +1.5"), 1.5);  // leading blanks and '+' are strtod's
  EXPECT_EQ(parse_double_stod("0x10"), 16.0);  // so is hexadecimal
  EXPECT_TRUE(std::isinf(*parse_double_stod("inf")));
  EXPECT_FALSE(parse_double_stod("1.5 "));  // trailing blanks are not
  EXPECT_FALSE(parse_double_stod("1.5x"));
  EXPECT_FALSE(parse_double_stod(""));
  EXPECT_FALSE(parse_double_stod("abc"));
  EXPECT_FALSE(parse_double_stod("1e999"));   // overflow
  EXPECT_FALSE(parse_double_stod("1e-400"));  // underflow
  EXPECT_FALSE(
      parse_double_stod(std::string("1\0"
                                    "2",
                                    3)));
}

TEST(Number, Int64IsDigitsWithAnOptionalMinus) {
  EXPECT_EQ(parse_int64("42"), 42);
  EXPECT_EQ(parse_int64("-7"), -7);
  EXPECT_EQ(parse_int64("9223372036854775807"), INT64_MAX);
  // The first is one past the range.
  for (const char* bad : {"9223372036854775808", "+7", " 7", "7 ", "7.0", "1e3", "", "-"})
    EXPECT_FALSE(parse_int64(bad)) << bad;
}
