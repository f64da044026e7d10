// The museum's walls (IPIN 2023 Track 3) from its recordings: one walk's walls carry its
// compass's error along the corridors it took, the other recordings' pooled find the building's.
// The reference is the walls of the landmark polylines (straight lines between landmarks).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "engine/wall_evidence.hpp"
#include "geo/georeference.hpp"
#include "geo/local_tangent_plane.hpp"
#include "tests/ipin_recordings.hpp"

namespace {

double apart_deg(double a, double b) {  // between two wall azimuths, modulo 90°
  const double d = std::fmod(std::fmod(a - b, 90.0) + 90.0, 90.0);
  return std::min(d, 90.0 - d);
}

}  // namespace

TEST(IpinWalls, TheOtherRecordingsFindTheMuseumsWalls) {
  const auto paths = traverse::testing::ipin_recording_paths();
  if (paths.empty())
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  std::vector<traverse::engine::WallEvidence> walls;
  traverse::engine::WallEvidence truth;
  std::vector<std::string> names;
  for (const auto& path : paths) {
    auto rec = traverse::testing::read_ipin_recording(path);
    const auto landmarks = rec.session.control_points;
    ASSERT_GE(landmarks.size(), 2u) << rec.name;
    const traverse::geo::LocalTangentPlane ltp(landmarks[0].lat, landmarks[0].lon, 0);
    for (std::size_t k = 0; k + 1 < landmarks.size(); ++k) {
      const auto a = ltp.to_local(landmarks[k].lat, landmarks[k].lon, 0);
      const auto b = ltp.to_local(landmarks[k + 1].lat, landmarks[k + 1].lon, 0);
      const double leg = std::hypot(b.e_m - a.e_m, b.n_m - a.n_m);
      if (leg > 1.0) truth.add(std::atan2(b.e_m - a.e_m, b.n_m - a.n_m), leg);
    }
    // As the server stores it: post-processed from the first landmark only.
    rec.session.control_points.resize(1);
    auto config = traverse::engine::config_for(rec.session);
    traverse::geo::resolve_earth_field(rec.session, config);
    const auto r = traverse::engine::reconstruct(rec.session, config, traverse::engine::Mode::post);
    ASSERT_TRUE(r.summary.walls) << rec.name;
    walls.push_back(*r.summary.walls);
    names.push_back(rec.name);
  }
  ASSERT_GT(truth.concentration(), 0.7);  // most landmark legs follow the walls (0.79)
  const double museum = truth.azimuth_deg();
  std::printf("museum's walls from the landmarks: %.1f deg\n", museum);
  double worst_alone = 0, worst_pooled = 0;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    traverse::engine::WallEvidence others;
    for (std::size_t j = 0; j < walls.size(); ++j)
      if (j != i) others.merge(walls[j]);
    const auto learnt = traverse::engine::learnt_grid_azimuth_deg(others);
    ASSERT_TRUE(learnt) << names[i];
    const double alone = apart_deg(walls[i].azimuth_deg(), museum);
    const double pooled = apart_deg(*learnt, museum);
    std::printf("%s: alone %.1f deg (off %.1f), from the others %.1f deg (off %.1f)\n",
                names[i].c_str(), walls[i].azimuth_deg(), alone, *learnt, pooled);
    worst_alone = std::max(worst_alone, alone);
    worst_pooled = std::max(worst_pooled, pooled);
    EXPECT_LT(pooled, 3.0) << names[i];
  }
  // One walk alone can be far off (a compass bent the same way along its corridors).
  EXPECT_GT(worst_alone, 10.0);
  EXPECT_LT(worst_pooled, worst_alone / 3);
}
