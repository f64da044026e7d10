// JSON from requests (issue 26, finding 8): nesting is bounded before any parse, and a
// submitted value is quoted in an error message only as far as its first 100 characters.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api/json_limits.hpp"
#include "api/native_session.hpp"
#include "api/sensorlogger.hpp"
#include "api/sensorlogger_push.hpp"
#include "api/walls_json.hpp"
#include "tests/unit/api_parse_error_of.hpp"

using nlohmann::json;
using traverse::api::json_excerpt;
using traverse::api::json_too_deep;
using traverse::test::parse_error_of;

namespace {

std::string nested(std::size_t depth, std::string_view inner = "1") {
  return std::string(depth, '[') + std::string(inner) + std::string(depth, ']');
}

std::string depth_error(std::string_view text, std::size_t max = traverse::api::kMaxJsonDepth) {
  const auto e = json_too_deep(text, max);
  return e ? e->what() : "within the limit";
}

}  // namespace

TEST(JsonLimits, DepthIsCountedOutsideStringsOnly) {
  EXPECT_EQ(depth_error(nested(64)), "within the limit");
  EXPECT_EQ(depth_error(nested(65)),
            "line 1: arrays and objects nest deeper than 64 levels; expected at most 64 (the "
            "nesting limit for JSON in requests)");
  EXPECT_EQ(json_too_deep(nested(65))->where.byte_offset, 64u);
  EXPECT_EQ(depth_error(R"({"a": "[[[[[[", "b": {"c": [1]}})", 3), "within the limit");
  // An escaped quote does not end a string; an escaped backslash before a quote does.
  EXPECT_EQ(depth_error(R"(["\"[[[[", 1])", 2), "within the limit");
  EXPECT_NE(depth_error(R"(["\\", [[[1]]]])", 3), "within the limit");
  EXPECT_EQ(depth_error("{\n\"a\": [[[\n[1]]]]}", 4).substr(0, 7), "line 3:");  // the 5th
  EXPECT_EQ(depth_error("[\"never closed [[[[", 2), "within the limit");  // the parser's to say
  EXPECT_EQ(depth_error(nested(100'000)).substr(0, 7), "line 1:");
}

TEST(JsonLimits, ExcerptsAreDumpUpToAHundredCharacters) {
  for (const char* text : {R"("fast")", "[1,2.5,null,true]", R"({"a":{"b":[]},"c":"d"})", "{}",
                           "[]", R"("\u00e9\n")", "-0.0"}) {
    const json v = json::parse(text);
    EXPECT_EQ(json_excerpt(v), v.dump()) << text;
  }
  const json deep = json::parse(nested(100'000));  // parsed without recursion; dump() would not be
  const std::string d = json_excerpt(deep);
  EXPECT_EQ(d, std::string(100, '[') + "\u2026");
  const json big = std::string(10'000'000, 'x');
  EXPECT_EQ(json_excerpt(big), "\"" + std::string(99, 'x') + "\u2026");
  std::string many = "[7";
  for (int i = 0; i < 10'000; ++i) many += ",7";
  EXPECT_EQ(json_excerpt(json::parse(many + "]")), many.substr(0, 100) + "\u2026");
  // A multi-byte character is not cut in two: the excerpt stops before it.
  const json accent = std::string(98, 'a') + "\u00e9zzzz";
  EXPECT_EQ(json_excerpt(accent), "\"" + std::string(98, 'a') + "\u2026");
  EXPECT_EQ(traverse::api::text_excerpt(std::string(300, 'k')).size(), 103u);
}

TEST(JsonLimits, EveryRequestJsonReaderRefusesDeepNesting) {
  const std::string deep = nested(100'000);
  const std::string native = R"({"format": "traverse-session/1", "x": )" + deep + "}";
  const std::string sl_json = "[{\"sensor\": \"Accelerometer\", \"v\": " + deep + "}]";
  const std::string push = R"({"messageId": 1, "sessionId": "s", "payload": )" + deep + "}";
  const std::string walls = R"({"calibration": )" + deep + "}";
  const std::string limit = "nest deeper than 64 levels";
  for (const auto& [what, error] :
       {std::pair{"native", parse_error_of([&] { traverse::api::parse_native_session(native); })},
        std::pair{"sensorlogger-json",
                  parse_error_of([&] { traverse::api::parse_sensorlogger_json(sl_json); })},
        std::pair{"push", parse_error_of([&] { traverse::api::parse_sensorlogger_push(push); })},
        std::pair{"walls", parse_error_of([&] { traverse::api::walls_from_json(walls); })}})
    EXPECT_NE(error.find(limit), std::string::npos) << what << ": " << error;
}
