#include <gtest/gtest.h>

#include <charconv>
#include <cmath>

#include "sim/simulator.hpp"

namespace traverse::sim {
namespace {

Truth small_truth() {
  Truth t;
  t.scenario = "a \"quoted\"\nname";
  t.lat0 = 46.5197;
  t.lon0 = 6.6323;
  t.h0 = 500;
  t.field = {21167.1, 1072.3, 42509.0};
  t.steps = {{1.5, 0.1 + 0.2, -3, 0.74, 359.99, 1.8}};
  t.path = {{0, 0, 0, 0, 12.5}, {0.1, 1e-300, engine::kNaN, 0, 0}};
  t.disturbed = {{3, 4.5}};
  t.placement = "belt";
  return t;
}

TEST(SimTruthJson, WritesExactFields) {
  const std::string j = truth_to_json(small_truth());
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_NE(j.find(R"("scenario":"a \"quoted\"\nname")"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("lat0":46.5197,"lon0":6.6323,"h0":500,)"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("field":{"north_nt":21167.1,"east_nt":1072.3,"down_nt":42509},)"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find(R"("e_m":[0.30000000000000004])"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("n_m":[0,null])"), std::string::npos) << j;  // NaN → null
  EXPECT_NE(j.find(R"("e_m":[0,1e-300])"), std::string::npos) << j;
  EXPECT_NE(j.find(R"("disturbed":[[3,4.5]],"gnss_outages":[],)"), std::string::npos) << j;
}

TEST(SimTruthJson, DoublesRoundTrip) {
  const double awkward = 0.1 * 3, tiny = 5e-324;
  Truth t = small_truth();
  t.lat0 = awkward;
  t.lon0 = tiny;
  const std::string j = truth_to_json(t);
  auto read = [&](const std::string& key) {
    const std::size_t at = j.find("\"" + key + "\":") + key.size() + 3;
    double v = 0;
    std::from_chars(j.data() + at, j.data() + j.size(), v);
    return v;
  };
  EXPECT_EQ(read("lat0"), awkward);
  EXPECT_EQ(read("lon0"), tiny);
}

TEST(SimTruthJson, BracketsBalanceOnARealTruth) {
  const std::string j = truth_to_json(simulate("loop").truth);
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const char c = j[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '{' || c == '[') ++depth;
    if (c == '}' || c == ']') --depth;
    ASSERT_GE(depth, 0) << i;
  }
  EXPECT_EQ(j.find(",,"), std::string::npos);
  EXPECT_EQ(depth, 0);
  EXPECT_EQ(j.find(",]"), std::string::npos);
  EXPECT_EQ(j.find("[,"), std::string::npos);
  EXPECT_EQ(j.find("nan"), std::string::npos);
}

}  // namespace
}  // namespace traverse::sim
