// The closed vocabularies the services check property filters against (db/feature_query.cpp)
// are the engine's names, and the trajectory modes the reconstruction job writes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "db/feature_query.hpp"
#include "engine/altitude.hpp"
#include "engine/motion_type.hpp"
#include "engine/step.hpp"

namespace {

std::vector<std::string> values_of(traverse::db::FeatureTable t, const std::string& name) {
  for (const auto& c : traverse::db::feature_schema(t).columns)
    if (c.name == name) return c.values;
  ADD_FAILURE() << "no column " << name;
  return {};
}

template <class E>
std::vector<std::string> names(std::initializer_list<E> all) {
  std::vector<std::string> out;
  for (const E e : all) out.emplace_back(traverse::engine::to_string(e));
  return out;
}

}  // namespace

TEST(StepValues, AreTheEnginesNames) {
  using traverse::db::FeatureTable;
  using traverse::engine::AzimuthSource;
  using traverse::engine::VerticalMode;
  std::vector<std::string> motions;
  for (const auto m : traverse::engine::kAllMotionTypes)
    motions.emplace_back(traverse::engine::to_string(m));
  EXPECT_EQ(values_of(FeatureTable::steps, "motion"), motions);
  EXPECT_EQ(values_of(FeatureTable::steps, "azimuth_source"),
            names({AzimuthSource::compass, AzimuthSource::gyro, AzimuthSource::fused,
                   AzimuthSource::held}));
  EXPECT_EQ(values_of(FeatureTable::steps, "vertical_mode"),
            names({VerticalMode::level, VerticalMode::slope, VerticalMode::stairs,
                   VerticalMode::elevator}));
  EXPECT_EQ(
      values_of(FeatureTable::steps, "altitude_datum"),
      names({traverse::engine::AltitudeDatum::start, traverse::engine::AltitudeDatum::ellipsoid}));
  EXPECT_EQ(values_of(FeatureTable::trajectories, "mode"),
            (std::vector<std::string>{"post", "realtime"}));
  EXPECT_TRUE(values_of(FeatureTable::steps, "session_id").empty());  // any text
}
