#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "api/walls_json.hpp"
#include "tests/unit/api_parse_error_of.hpp"

using traverse::api::walls_from_json;

namespace {

constexpr const char* kWalls =
    R"({"calibration":{"walls":{"azimuth_deg":12.5,"concentration":0.8,"straight_m":120}}})";

std::string collection(const std::string& geometry_type) {
  return R"({"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":)" +
         geometry_type + R"(,"coordinates":[[1,2],[3,4]]},"properties":)" + kWalls + "}]}";
}

std::string error_of(const std::string& text) {
  return traverse::test::parse_error_of([&] { walls_from_json(text); });
}

}  // namespace

TEST(WallsJson, ReadsASummaryAndATrajectory) {
  const auto summary = walls_from_json(kWalls);
  EXPECT_DOUBLE_EQ(summary.straight_m, 120);
  EXPECT_EQ(summary.sessions, 1);
  // The walls' direction is kept as a fourfold angle weighted by concentration × length.
  EXPECT_NEAR(std::atan2(summary.s, summary.c), 4 * 12.5 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(std::hypot(summary.c, summary.s), 0.8 * 120, 1e-9);
  const auto trajectory = walls_from_json(collection(R"("LineString")"));
  EXPECT_DOUBLE_EQ(trajectory.c, summary.c);
  EXPECT_DOUBLE_EQ(trajectory.s, summary.s);
}

TEST(WallsJson, ATypeThatIsNotAStringIsNamed) {
  // Found by fuzz_walls: a "type" member of another JSON type reached the JSON library's own
  // exception, and the CLI answered "type must be string" with exit status 1.
  const std::string top = error_of(R"({"type":{"walls":1},"calibration":{}})");
  EXPECT_NE(top.find("type: expected a string, found {\"walls\":1}"), std::string::npos) << top;
  const std::string geometry = error_of(collection("7"));
  EXPECT_NE(geometry.find("features[0].geometry.type: expected a string, found 7"),
            std::string::npos)
      << geometry;
}

TEST(WallsJson, WhatIsMissingIsSaid) {
  EXPECT_NE(error_of("[]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of(collection(R"("Point")")).find("expected the walk's LineString"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"calibration":{}})").find("calibration.walls"), std::string::npos);
  const std::string range =
      error_of(R"({"calibration":{"walls":{"azimuth_deg":95,"concentration":1,"straight_m":1}}})");
  EXPECT_NE(
      range.find("calibration.walls.azimuth_deg: expected a number between 0.0 and 90.0, found 95"),
      std::string::npos)
      << range;
}
