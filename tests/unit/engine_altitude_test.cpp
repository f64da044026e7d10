#include <gtest/gtest.h>

#include "tests/unit/test_normal.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/altitude.hpp"

namespace traverse::engine {
namespace {

using traverse::testing::Normal;

constexpr double kP0 = 1000.0;  // hPa at the start

// Inverse of the standard atmosphere: the pressure at altitude h above the start.
double pressure_at(double h) {
  return kP0 * std::pow(1 - h / 44330.8, 1 / 0.190263);
}

struct StepEvent {
  double t, length_m;
};

struct Judged {
  double t, length_m, true_altitude_m;
  StepAltitude a;
};

// A barometer at 10 Hz over a known altitude profile, white noise and weather drift; each step is
// handed to the filter 0.8 s after its foot strike, as the step detector decides it.
struct Rig {
  std::function<double(double)> profile;
  std::vector<StepEvent> steps;
  double noise_hpa = 0.03;
  double drift_hpa_per_h = 0;
  std::uint64_t seed = 1;
  AltitudeFilter filter;
  std::vector<Judged> judged;
  std::vector<std::pair<double, bool>> riding;  // (t, riding()) at every sample

  void run(double duration_s) {
    Normal noise{seed};
    std::size_t next = 0;
    for (int i = 0; i * 0.1 <= duration_s; ++i) {
      const double t = i * 0.1;
      const double p = pressure_at(profile(t)) + noise_hpa * noise() + drift_hpa_per_h * t / 3600;
      filter.update_pressure(t, p);
      while (next < steps.size() && steps[next].t <= t - 0.8) {
        const StepEvent& s = steps[next++];
        judged.push_back({s.t, s.length_m, profile(s.t), filter.on_step(s.t, s.length_m)});
      }
      riding.push_back({t, filter.riding()});
    }
  }
  int count(VerticalMode m, double t0, double t1) const {
    int n = 0;
    for (const Judged& j : judged) n += j.t >= t0 && j.t < t1 && j.a.mode == m;
    return n;
  }
};

// Steps at `hz` from t0 (inclusive) to t1 (exclusive).
void add_steps(std::vector<StepEvent>& steps, double t0, double t1, double hz, double length_m) {
  for (int i = 0; t0 + i / hz < t1 - 1e-9; ++i) steps.push_back({t0 + i / hz, length_m});
}

TEST(AltitudeAtmosphere, StandardAtmosphere) {
  EXPECT_DOUBLE_EQ(pressure_altitude_m(1013.25, 1013.25), 0.0);
  // 44330.8 · (1 − 0.9^0.190263)
  EXPECT_NEAR(pressure_altitude_m(900, 1000), 879.8165, 1e-3);
  // Near sea level 0.1 hPa is about 0.83 m (the seed's "0.1 mb ≈ 1 m").
  EXPECT_NEAR(pressure_altitude_m(999.9, 1000), 0.843, 0.001);
  EXPECT_EQ(to_string(VerticalMode::stairs), "stairs");
  EXPECT_EQ(to_string(VerticalMode::elevator), "elevator");
}

TEST(AltitudeLevel, LevelWalkStaysLevel) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rig rig;
    rig.seed = seed;
    rig.profile = [](double) { return 0.0; };
    add_steps(rig.steps, 2, 120, 1.7, 0.7);
    rig.run(122);
    double worst = 0;
    for (const Judged& j : rig.judged) worst = std::max(worst, std::abs(j.a.altitude_m));
    EXPECT_LE(worst, 0.3) << "seed " << seed;
    const int n = static_cast<int>(rig.judged.size());
    EXPECT_GE(rig.count(VerticalMode::level, 0, 200), n * 95 / 100) << "seed " << seed;
    EXPECT_TRUE(rig.filter.take_rides().empty());
  }
}

TEST(AltitudeSlope, RampOfFivePercent) {
  // 10 s level, 60 s up a 5 % ramp at 1.19 m/s (1.7 Hz × 0.7 m), then level.
  const double rate = 1.19 * 0.05;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Rig rig;
    rig.seed = seed;
    rig.profile = [rate](double t) { return rate * std::clamp(t - 12, 0.0, 60.0); };
    add_steps(rig.steps, 2, 95, 1.7, 0.7);
    rig.run(100);
    // After the first seconds of the ramp (the level band must be crossed first).
    const int ramp_steps = static_cast<int>(50 * 1.7);
    EXPECT_GE(rig.count(VerticalMode::slope, 22, 72), ramp_steps * 85 / 100) << "seed " << seed;
    EXPECT_EQ(rig.count(VerticalMode::stairs, 0, 100), 0) << "seed " << seed;
    EXPECT_NEAR(rig.judged.back().a.altitude_m, 60 * rate, 0.3) << "seed " << seed;
    double sum = 0;
    int n = 0;
    for (const Judged& j : rig.judged) {
      if (j.a.mode != VerticalMode::slope) continue;
      sum += j.a.horizontal_factor;
      ++n;
    }
    // cos(atan 0.05) = 0.998752
    EXPECT_NEAR(sum / n, 0.998752, 0.0015) << "seed " << seed;
  }
}

TEST(AltitudeStairs, TwoFloorsUp) {
  // 10 s level, 36 steps of 0.175 m up at 1.6 Hz (6.3 m), then 25 s level; storey 3.15 m.
  auto profile = [](double t) {
    if (t < 10) return 0.0;
    return 0.175 * std::min(std::floor((t - 10) * 1.6) + 1, 36.0);
  };
  const double t_top = 10 + 36 / 1.6;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rig rig;
    rig.seed = seed;
    rig.profile = profile;
    rig.filter.set_start_floor(0);
    rig.filter.set_storey_height(3.15);
    add_steps(rig.steps, 2, 10, 1.6, 0.7);
    add_steps(rig.steps, 10, t_top, 1.6, 0.3);
    add_steps(rig.steps, t_top, t_top + 25, 1.6, 0.7);
    rig.run(t_top + 26);
    EXPECT_GE(rig.count(VerticalMode::stairs, 10, t_top), 30) << "seed " << seed;
    EXPECT_EQ(rig.count(VerticalMode::stairs, 0, 10), 0) << "seed " << seed;
    // The barometer lags about a second: a step or three past the top may still climb.
    EXPECT_LE(rig.count(VerticalMode::stairs, t_top, t_top + 30), 3) << "seed " << seed;
    for (const Judged& j : rig.judged) {
      if (j.a.mode != VerticalMode::stairs) continue;
      EXPECT_GE(j.a.rise_m, 0.1625);
      EXPECT_LE(j.a.rise_m, 0.196);
      EXPECT_NEAR(j.a.horizontal_factor, std::sqrt(1 - std::pow(j.a.rise_m / j.length_m, 2)),
                  1e-12);
    }
    EXPECT_NEAR(rig.judged.back().a.altitude_m, 6.3, 0.3) << "seed " << seed;
    EXPECT_EQ(rig.judged.back().a.floor, 2) << "seed " << seed;
    EXPECT_EQ(rig.judged.front().a.floor, 0);
    // Level again once upstairs.
    EXPECT_GE(rig.count(VerticalMode::level, t_top + 5, t_top + 25), 30) << "seed " << seed;
  }
}

TEST(AltitudeElevator, RideOfEightMetres) {
  // Walk 12 s, stand; the car rises 8 m from t = 17 to 27 s (smooth start and stop); stand,
  // then walk out from t = 33 s.
  auto profile = [](double t) {
    const double x = std::clamp((t - 17) / 10, 0.0, 1.0);
    return 8 * x * x * (3 - 2 * x);
  };
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rig rig;
    rig.seed = seed;
    rig.profile = profile;
    rig.filter.set_start_floor(1);
    rig.filter.set_storey_height(4.0);
    add_steps(rig.steps, 2, 14, 1.7, 0.7);
    add_steps(rig.steps, 33, 48, 1.7, 0.7);
    rig.run(50);
    const std::vector<ElevatorRide> rides = rig.filter.take_rides();
    ASSERT_EQ(rides.size(), 1u) << "seed " << seed;
    EXPECT_NEAR(rides[0].height_m, 8, 0.3) << "seed " << seed;
    EXPECT_GT(rides[0].t_start, 16.0);
    EXPECT_LT(rides[0].t_start, 22.0);
    EXPECT_GT(rides[0].t_end, 26.0);
    EXPECT_LT(rides[0].t_end, 33.0);
    for (const auto& [t, riding] : rig.riding) {
      if (t >= 21 && t <= 26) {
        EXPECT_TRUE(riding) << "t " << t << " seed " << seed;
      }
      if (t < 16 || t > 33) {
        EXPECT_FALSE(riding) << "t " << t << " seed " << seed;
      }
    }
    EXPECT_TRUE(rig.filter.riding_at(24));
    EXPECT_FALSE(rig.filter.riding_at(12));
    // The first step out carries the ride; storey 4 m: two floors up.
    EXPECT_EQ(rig.count(VerticalMode::elevator, 33, 34), 1) << "seed " << seed;
    EXPECT_NEAR(rig.judged.back().a.altitude_m, 8, 0.3) << "seed " << seed;
    EXPECT_EQ(rig.judged.back().a.floor, 3) << "seed " << seed;
    EXPECT_TRUE(rig.filter.take_rides().empty());
  }
}

TEST(AltitudeWeather, DriftWhileStandingIsNotAFloor) {
  // 1 hPa/h for 10 minutes is 1.4 m of barometric altitude; standing, it is weather.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Rig rig;
    rig.seed = seed;
    rig.drift_hpa_per_h = 1.0;
    rig.profile = [](double) { return 0.0; };
    rig.filter.set_start_floor(0);
    rig.filter.set_storey_height(3.0);
    add_steps(rig.steps, 2, 12, 1.7, 0.7);
    add_steps(rig.steps, 612, 622, 1.7, 0.7);
    rig.run(625);
    for (const Judged& j : rig.judged) {
      EXPECT_EQ(j.a.floor, 0);
      EXPECT_LE(std::abs(j.a.altitude_m), 0.3) << "t " << j.t << " seed " << seed;
    }
    // Pressure rising by 1/6 hPa reads as 8.33 m/hPa · 1/6 = 1.39 m down.
    EXPECT_NEAR(rig.filter.weather_bias_m(), -1.39, 0.3) << "seed " << seed;
    EXPECT_TRUE(rig.filter.take_rides().empty());
  }
}

TEST(AltitudeNoBarometer, EverythingLevel) {
  AltitudeFilter f;
  f.set_start_floor(-1);
  for (int i = 0; i < 20; ++i) {
    const StepAltitude a = f.on_step(i * 0.6, 0.7);
    EXPECT_EQ(a.mode, VerticalMode::level);
    EXPECT_EQ(a.altitude_m, 0.0);
    EXPECT_EQ(a.floor, -1);
    EXPECT_EQ(a.horizontal_factor, 1.0);
  }
  EXPECT_FALSE(f.has_barometer());
  EXPECT_FALSE(f.riding());
  f.set_reference(11.4, 432.0);
  EXPECT_EQ(f.on_step(12.6, 0.7).altitude_m, 432.0);
}

TEST(AltitudeReference, AbsoluteOnceReferenced) {
  Rig rig;
  rig.profile = [](double t) { return t < 30 ? 0.0 : 0.02 * (t - 30); };  // then gently up
  add_steps(rig.steps, 2, 30, 1.7, 0.7);
  rig.run(31);
  // A control point at t = 20 s says 512.4 m.
  rig.filter.set_reference(20, 512.4);
  EXPECT_NEAR(rig.filter.altitude(), 512.4, 0.1);
  EXPECT_NEAR(rig.filter.on_step(31, 0.7).altitude_m, 512.4, 0.3);
  // Pressure samples out of order or impossible are ignored.
  rig.filter.update_pressure(10, 990);
  rig.filter.update_pressure(32, 2000);
  rig.filter.update_pressure(33, NAN);
  EXPECT_NEAR(rig.filter.on_step(33.5, 0.7).altitude_m, 512.4, 0.3);
}

TEST(AltitudeHorizontalFactor, ClippedForImpossibleRises) {
  // A rise larger than the step (a bad step length) is clipped to the minimum factor.
  // Stairs at 0.35 m/s vertical with steps of 0.1 m length: the ratio would exceed 1.
  Rig rig;
  rig.noise_hpa = 0.0;
  rig.filter.settings.min_horizontal_factor = 0.5;
  rig.profile = [](double t) { return t < 5 ? 0.0 : 0.35 * (t - 5); };
  add_steps(rig.steps, 2, 20, 2.0, 0.1);
  rig.run(21);
  int stairs = 0;
  for (const Judged& j : rig.judged) {
    EXPECT_GE(j.a.horizontal_factor, 0.5);
    EXPECT_LE(j.a.horizontal_factor, 1.0);
    if (j.a.mode == VerticalMode::stairs) {
      ++stairs;
      EXPECT_DOUBLE_EQ(j.a.horizontal_factor, 0.5);
    }
  }
  EXPECT_GT(stairs, 15);
}

}  // namespace
}  // namespace traverse::engine
