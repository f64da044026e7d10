// The simulator's motions other than forward walking: the `motion-patterns` scenario, its
// labelled truth, the displacement of each motion, the stairs reaching the barometer, and gait
// accelerations that differ the way bodies do.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sim/earth.hpp"
#include "sim/motion.hpp"
#include "sim/rotation.hpp"
#include "sim/scenarios.hpp"
#include "sim/simulator.hpp"
#include "sim/walk_plan.hpp"

namespace traverse::sim {
namespace {

Simulation motion_patterns(std::uint64_t seed) {
  ScenarioOptions o;
  o.seed = seed;
  return simulate("motion-patterns", o);
}

std::vector<std::pair<engine::MotionType, int>> runs(const Truth& t) {
  std::vector<std::pair<engine::MotionType, int>> r;
  for (const TruthStep& s : t.steps)
    if (r.empty() || r.back().first != s.motion)
      r.emplace_back(s.motion, 1);
    else
      ++r.back().second;
  return r;
}

double wrap180(double d) {
  return std::remainder(d, 360.0);
}

TEST(SimMotionPatterns, EveryMotionInOrderAndASecondSeedDiffers) {
  const Truth a = motion_patterns(1).truth, b = motion_patterns(2).truth;
  const engine::MotionType order[] = {
      engine::MotionType::forward,     engine::MotionType::backward, engine::MotionType::side_left,
      engine::MotionType::side_right,  engine::MotionType::turning,  engine::MotionType::stairs_up,
      engine::MotionType::stairs_down, engine::MotionType::forward};
  for (const Truth* t : {&a, &b}) {
    const auto r = runs(*t);
    ASSERT_EQ(r.size(), 8u);
    for (std::size_t i = 0; i < r.size(); ++i) EXPECT_EQ(r[i].first, order[i]) << i;
    EXPECT_NEAR(r[0].second, 20, 2);
    EXPECT_NEAR(r[1].second, 10, 2);
    EXPECT_NEAR(r[2].second, 10, 2);
    EXPECT_NEAR(r[3].second, 10, 2);
    EXPECT_GE(r[4].second, 4);  // 180° in steps of 30–45°
    EXPECT_LE(r[4].second, 6);
    EXPECT_EQ(r[5].second, 18);  // one stair a step
    EXPECT_EQ(r[6].second, 18);
    EXPECT_NEAR(r[7].second, 20, 2);
    // 10 s standing after the stairs (still once the last step has settled).
    ASSERT_EQ(t->still.size(), 3u);
    EXPECT_NEAR(t->still[1].second - t->still[1].first, 10.0 - kSettleS, 1e-9);
  }
  // Equivalent, not identical.
  EXPECT_NE(a.steps[5].t, b.steps[5].t);
  EXPECT_NE(a.steps[5].length_m, b.steps[5].length_m);
  EXPECT_NE(a.duration_s, b.duration_s);
}

TEST(SimMotionPatterns, EachMotionMovesItsWay) {
  const Truth t = motion_patterns(3).truth;
  auto facing = [&](double at) {  // the body's heading at a time
    const auto i = static_cast<std::size_t>(std::lround(at * 10));
    return t.path[std::min(i, t.path.size() - 1)].heading_deg;
  };
  double e = 0, n = 0, turned_from = -1, turned_to = -1;
  for (std::size_t i = 0; i < t.steps.size(); ++i) {
    const TruthStep& s = t.steps[i];
    const double mid = s.t - 0.5 / s.frequency_hz;
    if (s.motion == engine::MotionType::turning) {
      EXPECT_EQ(s.length_m, 0);  // no displacement in truth
      EXPECT_NEAR(s.e_m, e, 1e-9);
      EXPECT_NEAR(s.n_m, n, 1e-9);
      if (turned_from < 0) turned_from = facing(t.steps[i - 1].t + 0.6);
      turned_to = facing(s.t + 0.5);
    } else {
      const double offset = azimuth_offset_rad(s.motion) / kDegree;
      EXPECT_NEAR(wrap180(s.azimuth_deg - facing(mid) - offset), 0, 3) << i;
      EXPECT_GT(s.length_m, 0.2) << i;
    }
    e = s.e_m;
    n = s.n_m;
  }
  EXPECT_NEAR(wrap180(turned_to - turned_from), 180, 2);
  // Backwards and sideways the steps are shorter; a stair's going is fixed.
  std::array<double, engine::kMotionTypes> sum{}, count{};
  for (const TruthStep& s : t.steps) {
    sum[index_of(s.motion)] += s.length_m;
    ++count[index_of(s.motion)];
    if (s.motion == engine::MotionType::stairs_up || s.motion == engine::MotionType::stairs_down) {
      EXPECT_NEAR(s.length_m, kStairGoingM, 1e-9);
    }
  }
  auto mean = [&](engine::MotionType m) { return sum[index_of(m)] / count[index_of(m)]; };
  EXPECT_NEAR(mean(engine::MotionType::forward), 0.74, 0.05);
  EXPECT_NEAR(mean(engine::MotionType::backward), 0.6 * 0.74, 0.05);
  EXPECT_NEAR(mean(engine::MotionType::side_left), 0.5 * 0.74, 0.05);
  EXPECT_NEAR(mean(engine::MotionType::side_right), 0.5 * 0.74, 0.05);
}

TEST(SimMotionPatterns, StairsReachTheBarometer) {
  const Simulation sim = motion_patterns(4);
  const Truth& t = sim.truth;
  // The ground height: 18 stairs of 0.17 m up, then down again.
  double top_t = 0, top = 0;
  for (const TruthSample& p : t.path)
    if (p.u_m > top) {
      top = p.u_m;
      top_t = p.t;
    }
  EXPECT_NEAR(top, 18 * kStairRiseM, 1e-9);
  EXPECT_NEAR(t.path.back().u_m, 0, 1e-9);
  double previous = 0;
  for (const TruthStep& s : t.steps) {
    const auto i = static_cast<std::size_t>(std::lround(s.t * 10));
    const double u = t.path[i].u_m;  // within 0.1 s of the foot strike: nearly the stair's
    if (s.motion == engine::MotionType::stairs_up) {
      EXPECT_NEAR(u - previous, kStairRiseM, 0.05);
    }
    if (s.motion == engine::MotionType::stairs_down) {
      EXPECT_NEAR(u - previous, -kStairRiseM, 0.05);
    }
    previous = u;
  }
  // Pressure on the landing against the start, 5 samples each side averaged (σ 0.02 hPa).
  const engine::PressureSeries& b = sim.session.barometer;
  auto mean_between = [&](double from, double to) {
    double sum = 0;
    int k = 0;
    for (std::size_t i = 0; i < b.t.size(); ++i)
      if (b.t[i] >= from && b.t[i] <= to) {
        sum += b.pressure_hpa[i];
        ++k;
      }
    EXPECT_GE(k, 3);
    return sum / k;
  };
  const double device = t.device_height_m, h0 = t.h0;
  const double expected = isa_pressure_hpa(h0 + device + top) - isa_pressure_hpa(h0 + device);
  EXPECT_NEAR(expected, -0.36, 0.02);  // ≈ 0.12 hPa per metre at 500 m
  EXPECT_NEAR(mean_between(top_t - 0.1, top_t + 0.9) - mean_between(1, 14), expected, 0.05);
}

// The body-frame gait accelerations over each step (world specific force minus gravity, along
// the facing direction, its left and up), from the motion model itself.
struct StepStats {
  double surge_sin = 0;    // mean of a_forward · sin 2πu: < 0 braking after the strike
  double lateral_sin = 0;  // the same on the left axis
  double forward_rms = 0, left_rms = 0, up_rms = 0;
  double h1 = 0, h2 = 0, phase1 = 0;  // vertical harmonics: amplitudes, phase of the first
};

std::vector<std::pair<engine::MotionType, StepStats>> gait_stats() {
  const Script script = scenario_script("motion-patterns");
  Random walk(5, 1), body(5, 2);
  StepModel model;
  Motion m(plan_walk(script, model, walk), placement_named("belt"), {}, 0, 0, 9.81, body);
  std::vector<std::pair<engine::MotionType, StepStats>> out;
  const auto& steps = m.plan().steps;
  for (const PlannedStep& s : steps) {
    if (s.bout_first || s.bout_last) continue;  // ramped in or out
    StepStats st;
    double c1 = 0, s1 = 0, c2 = 0, s2 = 0;
    constexpr int kN = 200;
    for (int k = 0; k < kN; ++k) {
      const double u = (k + 0.5) / kN, t = s.t_begin + u * (s.t_end - s.t_begin);
      const Vec3 w = m.attitude(t) * m.specific_force(t);
      const double psi = m.heading(t);
      const double f = w[0] * std::sin(psi) + w[1] * std::cos(psi);
      const double l = -w[0] * std::cos(psi) + w[1] * std::sin(psi);
      const double up = w[2] - 9.81, x = 2 * kPi * u;
      st.surge_sin += f * std::sin(x) / kN;
      st.lateral_sin += l * std::sin(x) / kN;
      st.forward_rms += f * f / kN;
      st.left_rms += l * l / kN;
      st.up_rms += up * up / kN;
      c1 += up * std::cos(x);
      s1 += up * std::sin(x);
      c2 += up * std::cos(2 * x);
      s2 += up * std::sin(2 * x);
    }
    st.forward_rms = std::sqrt(st.forward_rms);
    st.left_rms = std::sqrt(st.left_rms);
    st.up_rms = std::sqrt(st.up_rms);
    st.h1 = std::hypot(c1, s1);
    st.h2 = std::hypot(c2, s2);
    st.phase1 = std::atan2(s1, c1);  // the fundamental's peak after the strike, rad
    out.emplace_back(s.motion, st);
  }
  return out;
}

TEST(SimMotionPatterns, GaitAccelerationsDifferAsBodiesDo) {
  const auto stats = gait_stats();
  // Mean vertical RMS per motion: stairs do more vertical work than level walking.
  std::array<double, engine::kMotionTypes> up{}, count{};
  for (const auto& [m, s] : stats) {
    up[index_of(m)] += s.up_rms;
    ++count[index_of(m)];
  }
  for (std::size_t k = 0; k < engine::kMotionTypes - 1; ++k) {
    ASSERT_GE(count[k], 2) << to_string(engine::kAllMotionTypes[k]);
    up[k] /= count[k];
  }
  const double forward_up = up[index_of(engine::MotionType::forward)];
  EXPECT_GT(up[index_of(engine::MotionType::stairs_up)], 1.15 * forward_up);
  EXPECT_GT(up[index_of(engine::MotionType::stairs_down)], 1.15 * forward_up);
  EXPECT_LT(up[index_of(engine::MotionType::turning)], 0.6 * forward_up);
  for (const auto& [m, s] : stats) {
    const std::string name(to_string(m));
    switch (m) {
      case engine::MotionType::forward:
        EXPECT_LT(s.surge_sin, -0.3) << "braking after the strike";
        EXPECT_GT(s.forward_rms, 2 * std::abs(s.lateral_sin));
        EXPECT_LT(s.h2, 0.5 * s.h1);
        EXPECT_NEAR(s.phase1, 0, 0.2);
        break;
      case engine::MotionType::backward:
        EXPECT_GT(s.surge_sin, 0.3) << "braking and propulsion swapped";
        break;
      case engine::MotionType::side_left:
      case engine::MotionType::side_right:
        EXPECT_GT(s.left_rms, 1.5 * s.forward_rms) << name;
        // Moving left, the strike brakes towards the right (negative left), and vice versa.
        EXPECT_LT((m == engine::MotionType::side_left ? 1 : -1) * s.lateral_sin, -0.25) << name;
        break;
      case engine::MotionType::stairs_up:
        EXPECT_NEAR(s.phase1, 0.9, 0.2) << "the lift after the contact";
        EXPECT_LT(s.forward_rms, 0.7 * 1.3);
        break;
      case engine::MotionType::stairs_down:
        EXPECT_GT(s.h2, 0.6 * s.h1) << "a sharp landing";
        break;
      case engine::MotionType::turning:
        EXPECT_LT(s.forward_rms, 0.1);
        break;
      default:
        break;
    }
  }
}

TEST(SimMotionPatterns, TruthJsonCarriesTheMotion) {
  const Truth t = motion_patterns(1).truth;
  const std::string j = truth_to_json(t);
  EXPECT_NE(j.find(R"("motion":["forward","forward",)"), std::string::npos);
  int side_left = 0;
  for (std::size_t at = j.find("\"side_left\""); at != std::string::npos;
       at = j.find("\"side_left\"", at + 1))
    ++side_left;
  int truth_side_left = 0;
  for (const TruthStep& s : t.steps) truth_side_left += s.motion == engine::MotionType::side_left;
  EXPECT_EQ(side_left, truth_side_left);
  EXPECT_NE(j.find(R"("stairs_down","stairs_down")"), std::string::npos);
}

}  // namespace
}  // namespace traverse::sim
