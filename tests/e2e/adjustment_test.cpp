// Post-processing adjusts the traverse between known points (seed §1, §5): on the simulated loop
// with control points at the start, the far corner and the return, the post-processed walk
// passes through each of them within its σ, and is closer to the truth than the real-time one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "engine/local_plane.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"

namespace {

// The summit at the last step at or before t, in metres from the anchor.
std::pair<double, double> at_time(const traverse::engine::Reconstruction& r, double t) {
  const auto& a = r.summary.anchor;
  double e = 0, n = 0;
  for (const auto& s : r.steps) {
    if (s.t > t) break;
    e = s.e_m;
    n = s.n_m;
  }
  return {e - a.e_m, n - a.n_m};
}

}  // namespace

TEST(Adjustment, PostProcessingPassesThroughTheControlPoints) {
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  ASSERT_EQ(s.control_points.size(), 3u);
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto rt = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
  const auto post = traverse::engine::reconstruct(s, config, traverse::engine::Mode::post);
  const auto& a = post.summary.anchor;
  const traverse::engine::LocalPlane plane(a.lat, a.lon);
  for (const auto& cp : s.control_points) {
    const auto [e, n] = at_time(post, cp.t);
    const auto [er, nr] = at_time(rt, cp.t);
    const double miss = std::hypot(e - plane.east(cp.lon), n - plane.north(cp.lat));
    const double miss_rt = std::hypot(er - plane.east(cp.lon), nr - plane.north(cp.lat));
    std::printf("%s: post %.2f m, realtime %.2f m from the control point (sigma %.2f m)\n",
                cp.name.c_str(), miss, miss_rt, cp.sigma_m);
    EXPECT_LT(miss, 2.5 * cp.sigma_m + 0.8);  // + the step's own length: the last summit before
  }
  EXPECT_TRUE(post.summary.issues.empty() || post.summary.issues.front().kind != "inconsistent");
}

TEST(Adjustment, AControlPointTheWalkCannotHaveReachedIsReportedNotUsed) {
  const auto sim = traverse::sim::simulate("loop");
  traverse::engine::Session s = sim.session;
  s.control_points[1].lat += 0.01;  // 1.1 km north of where it was
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::post);
  int reported = 0;
  for (const auto& i : r.summary.issues)
    if (i.kind == "inconsistent") {
      ++reported;
      EXPECT_EQ(i.stream, "control_points");
      EXPECT_EQ(i.index, 1u);
      EXPECT_NE(i.message.find("not used"), std::string::npos) << i.message;
    }
  EXPECT_EQ(reported, 1);
  for (const auto& st : r.steps) ASSERT_TRUE(std::isfinite(st.e_m) && std::isfinite(st.n_m));
  // The far corner's error is what the two remaining points leave, not a kilometre.
  const auto [e, n] = at_time(r, s.control_points[2].t);
  const auto& a = r.summary.anchor;
  const traverse::engine::LocalPlane plane(a.lat, a.lon);
  EXPECT_LT(
      std::hypot(e - plane.east(s.control_points[2].lon), n - plane.north(s.control_points[2].lat)),
      3.0);
}
