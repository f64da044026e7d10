// One altitude datum per walk (engine/altitude_datum.hpp): the filter says which datum each step
// is in, and post-processing moves the steps relative to the start into the absolute one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/altitude.hpp"
#include "engine/altitude_datum.hpp"
#include "engine/step.hpp"

namespace traverse::engine {
namespace {

TEST(AltitudeDatum, TheFilterIsRelativeToTheStartUntilAReference) {
  AltitudeFilter f;
  for (int k = 0; k <= 50; ++k) f.update_pressure(0.2 * k, 1000.0);  // 10 s level
  EXPECT_TRUE(std::isnan(f.start_height_m()));
  const StepAltitude before = f.on_step(5, 0.7);
  EXPECT_EQ(before.datum, AltitudeDatum::start);
  EXPECT_NEAR(before.altitude_m, 0, 0.05);
  f.set_reference(5, 420);
  const StepAltitude after = f.on_step(5.6, 0.7);
  EXPECT_EQ(after.datum, AltitudeDatum::ellipsoid);
  EXPECT_NEAR(after.altitude_m, 420, 0.05);
  EXPECT_NEAR(f.start_height_m(), 420, 0.05);
}

TEST(AltitudeDatum, PostProcessingMovesOnlyTheStepsRelativeToTheStart) {
  std::vector<Step> walk(4);
  for (int i = 0; i < 4; ++i) {
    walk[i].altitude_m = i < 2 ? 0.1 * i : 500.0 + 0.1 * i;
    walk[i].altitude_datum = i < 2 ? AltitudeDatum::start : AltitudeDatum::ellipsoid;
  }
  std::vector<Step> unknown = walk;
  one_altitude_datum(unknown, NAN);  // no known height: nothing to give
  EXPECT_EQ(unknown[0].altitude_datum, AltitudeDatum::start);
  EXPECT_EQ(unknown[0].altitude_m, 0.0);
  one_altitude_datum(walk, 500.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(walk[i].altitude_datum, AltitudeDatum::ellipsoid);
    EXPECT_DOUBLE_EQ(walk[i].altitude_m, 500.0 + 0.1 * i);
  }
}

}  // namespace
}  // namespace traverse::engine
