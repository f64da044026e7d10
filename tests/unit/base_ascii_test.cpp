#include <gtest/gtest.h>

#include "base/ascii.hpp"

using namespace traverse::base;

TEST(Ascii, TrimStripsOnlyTheNamedBlanks) {
  EXPECT_EQ(trim(" \tx y\t ", kSpaceTab), "x y");
  EXPECT_EQ(trim("\rx\r", kSpaceTab), "\rx\r");
  EXPECT_EQ(trim(" x\r", kLineSpace), "x");
  EXPECT_EQ(trim("\nx\n", kLineSpace), "\nx\n");
  EXPECT_EQ(trim("\n\r x \t\n", kXmlSpace), "x");
  EXPECT_EQ(trim("\vx\f", kXmlSpace), "\vx\f");
  EXPECT_EQ(trim(" \t\n\v\f\rx \t\n\v\f\r", kCSpace), "x");
  EXPECT_EQ(trim("\xC2\xA0x", kCSpace), "\xC2\xA0x");  // U+00A0 is no blank here
}

TEST(Ascii, TrimOfBlanksOnlyIsEmpty) {
  EXPECT_EQ(trim("", kCSpace), "");
  EXPECT_EQ(trim(" \t\r\n", kXmlSpace), "");
  EXPECT_EQ(trim_front(" \t", kSpaceTab), "");
  EXPECT_EQ(trim_back("\r\r", kLineSpace), "");
}

TEST(Ascii, TrimFrontAndBackAreOneSidedEach) {
  EXPECT_EQ(trim_front("  x  ", kSpaceTab), "x  ");
  EXPECT_EQ(trim_back("  x  ", kSpaceTab), "  x");
  // Sensor Logger's fields: blanks at both ends, the '\r' of a CRLF line only at the end.
  EXPECT_EQ(trim_back(trim_front("\r 1.5\t\r", kSpaceTab), kLineSpace), "\r 1.5");
}

TEST(Ascii, LowerFoldsAsciiLettersOnly) {
  EXPECT_EQ(lower("GetFeature-WFS_2.0"), "getfeature-wfs_2.0");
  EXPECT_EQ(lower("\xC3\x89T\xC3\xA9"), "\xC3\x89t\xC3\xA9");  // "ÉTé": the UTF-8 bytes stay
  EXPECT_EQ(lower(std::string_view("A\0B", 3)), std::string("a\0b", 3));
  EXPECT_EQ(lower('@'), '@');  // the byte before 'A'
  EXPECT_EQ(lower('['), '[');  // and after 'Z'
}

TEST(Ascii, CaseBlindComparison) {
  EXPECT_TRUE(iequals("EPSG:4326", "epsg:4326"));
  EXPECT_FALSE(iequals("epsg", "epsg:"));
  EXPECT_FALSE(iequals("\xC3\x89", "\xC3\xA9"));  // É and é differ outside ASCII
  EXPECT_TRUE(istarts_with("Bearer abc", "bearer "));
  EXPECT_FALSE(istarts_with("Bear", "bearer "));
  EXPECT_TRUE(istarts_with("x", ""));
}
