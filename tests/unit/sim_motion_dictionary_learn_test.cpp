// The motion dictionary the engine ships with (engine/data/motion_dictionary_data.cpp), as
// learnt from the simulator's labelled `motion-patterns` walk by tools/learn_motion_dictionary.cpp.
// To regenerate it after a change to the simulator's gaits or to the pattern definition:
//
//   cmake --build build/release --target learn_motion_dictionary
//   build/release/learn_motion_dictionary
//
// The tests classify other seeds (tests/unit/sim_motion_classifier_test.cpp).
#include <gtest/gtest.h>

#include "engine/motion_dictionary.hpp"

namespace traverse::engine {
namespace {

// The stored dictionary is what learning makes: a unit-norm template for every motion that
// steps (turning too, when the detector saw those steps), for both placements.
TEST(SimMotionDictionaryLearning, StoredDictionaryCoversTheMotions) {
  const auto d = default_motion_dictionary();
  for (const MotionType m :
       {MotionType::forward, MotionType::backward, MotionType::side_left, MotionType::side_right,
        MotionType::stairs_up, MotionType::stairs_down}) {
    int n = 0;
    for (const MotionTemplate& t : d) n += t.type == m;
    EXPECT_EQ(n, 2) << to_string(m);
  }
  for (const MotionTemplate& t : d) {
    EXPECT_NE(t.type, MotionType::standing);
    double e = 0;
    for (const float x : t.shape) e += static_cast<double>(x) * x;
    EXPECT_NEAR(e, 1.0, 1e-4) << to_string(t.type);
  }
}

}  // namespace
}  // namespace traverse::engine
