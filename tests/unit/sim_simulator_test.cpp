#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "sim/rotation.hpp"
#include "sim/simulator.hpp"

namespace traverse::sim {
namespace {

struct Mean3 {
  double x = 0, y = 0, z = 0;
  int n = 0;
};

// Mean of a stream over [from, to].
Mean3 mean_over(const engine::Vec3Series& s, double from, double to) {
  Mean3 m;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.t[i] >= from && s.t[i] <= to) {
      m.x += s.x[i];
      m.y += s.y[i];
      m.z += s.z[i];
      ++m.n;
    }
  m.x /= m.n;
  m.y /= m.n;
  m.z /= m.n;
  return m;
}

const Simulation& cached(const std::string& scenario, const std::string& placement = "belt") {
  static std::map<std::string, Simulation> cache;
  const std::string key = scenario + "/" + placement;
  auto it = cache.find(key);
  if (it == cache.end()) {
    ScenarioOptions o;
    o.placement = placement;
    it = cache.emplace(key, simulate(scenario, o)).first;
  }
  return it->second;
}

TEST(SimSimulator, NamesAndErrors) {
  const auto names = scenario_names();
  for (const char* n : {"straight", "loop", "disturbed-street", "standing", "intermittent-gnss"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const ScenarioName& s : scenarios()) EXPECT_FALSE(s.description.empty()) << s.name;
  try {
    simulate("ziggurat");
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\"ziggurat\""), std::string::npos) << what;
    EXPECT_NE(what.find("intermittent-gnss"), std::string::npos) << what;
  }
  ScenarioOptions teacup;
  teacup.placement = "teacup";
  EXPECT_THROW(simulate("straight", teacup), std::invalid_argument);
}

bool same(const engine::Vec3Series& a, const engine::Vec3Series& b) {
  return a.t == b.t && a.x == b.x && a.y == b.y && a.z == b.z;
}

TEST(SimSimulator, SameSeedSameSession) {
  ScenarioOptions o;
  o.seed = 42;
  const Simulation a = simulate("loop", o), b = simulate("loop", o);
  EXPECT_TRUE(same(a.session.accelerometer, b.session.accelerometer));
  EXPECT_TRUE(same(a.session.gyroscope, b.session.gyroscope));
  EXPECT_TRUE(same(a.session.magnetometer, b.session.magnetometer));
  EXPECT_EQ(a.session.barometer.pressure_hpa, b.session.barometer.pressure_hpa);
  EXPECT_EQ(a.session.gnss.t, b.session.gnss.t);
  EXPECT_EQ(a.session.gnss.lat, b.session.gnss.lat);
  EXPECT_EQ(a.session.gnss.lon, b.session.gnss.lon);
  EXPECT_EQ(truth_to_json(a.truth), truth_to_json(b.truth));
  o.seed = 43;
  const Simulation c = simulate("loop", o);
  EXPECT_FALSE(same(a.session.accelerometer, c.session.accelerometer));
  EXPECT_NE(a.truth.steps.size() + a.truth.steps.back().t,
            c.truth.steps.size() + c.truth.steps.back().t);
}

TEST(SimSimulator, SessionShape) {
  const Simulation& sim = cached("loop");
  const engine::Session& s = sim.session;
  EXPECT_EQ(s.format, "traverse-session/1");
  EXPECT_EQ(s.device.id, "sim-belt");
  EXPECT_EQ(to_string(s.device.placement), "belt");
  EXPECT_EQ(s.device.forward_axis, "-z");
  EXPECT_DOUBLE_EQ(*s.t0_unix, 1780304400);  // 2026-06-01T09:00:00Z
  EXPECT_DOUBLE_EQ(s.subject.height_m, 1.78);
  const double d = sim.truth.duration_s;
  // Nominal rates, a few dropped samples, strictly increasing clocks with different starts.
  EXPECT_NEAR(static_cast<double>(s.accelerometer.size()), 100 * d, 0.005 * 100 * d);
  EXPECT_NEAR(static_cast<double>(s.gyroscope.size()), 100 * d, 0.005 * 100 * d);
  EXPECT_NEAR(static_cast<double>(s.magnetometer.size()), 50 * d, 0.006 * 50 * d);
  EXPECT_NEAR(static_cast<double>(s.barometer.size()), 5 * d, 2);
  EXPECT_NEAR(static_cast<double>(s.gnss.size()), d - 3, 2);
  for (const auto* t :
       {&s.accelerometer.t, &s.gyroscope.t, &s.magnetometer.t, &s.barometer.t, &s.gnss.t}) {
    for (std::size_t i = 1; i < t->size(); ++i) ASSERT_GT((*t)[i], (*t)[i - 1]);
    EXPECT_GE(t->front(), 0);
    EXPECT_LE(t->back(), d);
  }
  EXPECT_NE(s.accelerometer.t.front(), s.gyroscope.t.front());
  EXPECT_GT(s.gnss.t.front(), 1.9);
  // Uneven: intervals jitter around 10 ms.
  double shortest = 1, longest = 0;
  for (std::size_t i = 1; i < s.accelerometer.size(); ++i) {
    shortest = std::min(shortest, s.accelerometer.t[i] - s.accelerometer.t[i - 1]);
    longest = std::max(longest, s.accelerometer.t[i] - s.accelerometer.t[i - 1]);
  }
  EXPECT_LT(shortest, 0.0095);
  EXPECT_GT(longest, 0.0195);  // at least one dropped sample
}

TEST(SimSimulator, StepsReproduceThePath) {
  for (const char* name : {"straight", "loop", "disturbed-street", "intermittent-gnss"}) {
    const Truth& t = cached(name).truth;
    ASSERT_FALSE(t.steps.empty()) << name;
    double e = 0, n = 0, walked = 0;
    for (const TruthStep& s : t.steps) {
      e += s.length_m * std::sin(s.azimuth_deg * kDegree);  // seed §5: E = E0 + Σ d sin α
      n += s.length_m * std::cos(s.azimuth_deg * kDegree);
      walked += s.length_m;
      ASSERT_NEAR(e, s.e_m, 1e-6) << name;
      ASSERT_NEAR(n, s.n_m, 1e-6) << name;
      ASSERT_GE(s.azimuth_deg, 0);
      ASSERT_LT(s.azimuth_deg, 360);
    }
    EXPECT_NEAR(t.path.back().e_m, e, 1e-6) << name;
    EXPECT_NEAR(t.path.back().n_m, n, 1e-6) << name;
    EXPECT_NEAR(walked, t.distance_m, 1e-6) << name;
    EXPECT_NEAR(t.path.back().t, t.duration_s, 0.1) << name;
    // Between samples the walker moves at walking pace at most.
    for (std::size_t i = 1; i < t.path.size(); ++i)
      ASSERT_LT(std::hypot(t.path[i].e_m - t.path[i - 1].e_m, t.path[i].n_m - t.path[i - 1].n_m),
                0.25);
  }
  const Truth& straight = cached("straight").truth;
  EXPECT_NEAR(std::hypot(straight.steps.back().e_m, straight.steps.back().n_m), 200, 1e-6);
  EXPECT_NEAR(straight.steps.back().azimuth_deg, 62, 1e-6);
  const Truth& loop = cached("loop").truth;
  EXPECT_NEAR(loop.steps.back().e_m, 0, 1e-6);  // closed
  EXPECT_NEAR(loop.steps.back().n_m, 0, 1e-6);
  EXPECT_NEAR(loop.distance_m, 400, 6);
}

TEST(SimSimulator, StillPeriodAccelerometerIsGravity) {
  for (const char* placement : {"belt", "hand"}) {
    const Simulation& sim = cached("straight", placement);
    const auto [from, to] = sim.truth.still.front();
    EXPECT_DOUBLE_EQ(from, 0);
    EXPECT_GE(to, 10);
    const Mean3 a = mean_over(sim.session.accelerometer, from, to);
    EXPECT_NEAR(std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), 9.806, 0.06) << placement;
    // Upright on the belt, gravity reads along +y; flat in the hand, mostly along +z.
    if (std::string(placement) == "belt") {
      EXPECT_GT(a.y, 9.7);
    }
    if (std::string(placement) == "hand") {
      EXPECT_NEAR(a.z, 9.806 * std::cos(20 * kDegree), 0.1);
    }
  }
}

TEST(SimSimulator, StillPeriodGyroscopeIsTheBias) {
  for (const char* name : {"straight", "loop", "standing"}) {
    const Simulation& sim = cached(name);
    const auto [from, to] = sim.truth.still.front();
    const Mean3 g = mean_over(sim.session.gyroscope, from, to);
    const auto& bias = sim.truth.gyro_bias_rad_s;
    EXPECT_NEAR(g.x, bias[0], 0.1 * kDegree) << name;
    EXPECT_NEAR(g.y, bias[1], 0.1 * kDegree) << name;
    EXPECT_NEAR(g.z, bias[2], 0.1 * kDegree) << name;
    for (const double b : bias) {
      EXPECT_GE(std::abs(b), 0.5 * kDegree);
      EXPECT_LE(std::abs(b), 1.0 * kDegree);
    }
  }
}

TEST(SimSimulator, StillPeriodMagnetometerMatchesFieldAndIron) {
  const Simulation& sim = cached("straight");
  const Truth& t = sim.truth;
  const auto [from, to] = t.still.front();
  const Mean3 m = mean_over(sim.session.magnetometer, from, to);
  // Undo the iron: field = soft⁻¹ (m − hard); solve the 3×3 by Cramer's rule.
  const Vec3 r{m.x - t.hard_iron_ut[0], m.y - t.hard_iron_ut[1], m.z - t.hard_iron_ut[2]};
  Mat3 s;
  s.m = t.soft_iron;
  auto det = [](const Mat3& a) {
    return a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) -
           a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
           a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
  };
  Vec3 field;
  for (int c = 0; c < 3; ++c) {
    Mat3 a = s;
    for (int row = 0; row < 3; ++row) a(row, c) = r[static_cast<std::size_t>(row)];
    field[static_cast<std::size_t>(c)] = det(a) / det(s);
  }
  EXPECT_NEAR(norm(field), 47.5, 0.3);
  // Belt upright: device z points backwards, the field dips down along −y.
  EXPECT_NEAR(field[1], -47.5 * std::sin(63.5 * kDegree), 0.8);
  // The raw magnitude is not the field's: the iron is really there.
  EXPECT_GT(std::abs(std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z) - 47.5), 1.0);
}

// A tilt-compensated compass from the still period's means: the device's forward axis must point
// along the truth heading once the iron is removed and the declination added.
TEST(SimSimulator, StillPeriodCompassPointsAlongTheTruthHeading) {
  for (const char* placement : {"belt", "hand"}) {
    const Simulation& sim = cached("straight", placement);
    const Truth& t = sim.truth;
    const auto [from, to] = t.still.front();
    const Mean3 a = mean_over(sim.session.accelerometer, from, to);
    const Mean3 m = mean_over(sim.session.magnetometer, from, to);
    Mat3 soft;
    soft.m = t.soft_iron;
    // Invert the (near-identity) soft iron by fixed-point iteration: b = m' − (S − I) b.
    const Vec3 raw{m.x - t.hard_iron_ut[0], m.y - t.hard_iron_ut[1], m.z - t.hard_iron_ut[2]};
    Vec3 b = raw;
    for (int i = 0; i < 60; ++i) b = raw - (soft * b - b);
    const Vec3 up = (1.0 / std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z)) * Vec3{a.x, a.y, a.z};
    Vec3 east{b[1] * up[2] - b[2] * up[1], b[2] * up[0] - b[0] * up[2],
              b[0] * up[1] - b[1] * up[0]};  // B × up: magnetic east
    east = (1.0 / norm(east)) * east;
    const Vec3 north{up[1] * east[2] - up[2] * east[1], up[2] * east[0] - up[0] * east[2],
                     up[0] * east[1] - up[1] * east[0]};
    const Vec3 forward = std::string(placement) == "belt" ? Vec3{0, 0, -1} : Vec3{0, 1, 0};
    const double magnetic = std::atan2(dot(forward, east), dot(forward, north)) / kDegree;
    const double declination = std::atan2(t.field.east_nt, t.field.north_nt) / kDegree;
    EXPECT_NEAR(magnetic + declination, 62, 1.0) << placement;
    EXPECT_NEAR(t.path.front().heading_deg, 62, 1e-9);
  }
}

// Strapdown: integrate the bias-corrected gyroscope from the still attitude and follow the
// heading of the device's forward axis.
double integrated_heading_change(const Simulation& sim, double until, Vec3 forward) {
  const engine::Session& s = sim.session;
  const auto [from, to] = sim.truth.still.front();
  const Mean3 a = mean_over(s.accelerometer, from, to);
  // World up in the device frame from gravity; any yaw will do for a heading change.
  const Vec3 up = (1.0 / std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z)) * Vec3{a.x, a.y, a.z};
  Vec3 east{forward[1] * up[2] - forward[2] * up[1], forward[2] * up[0] - forward[0] * up[2],
            forward[0] * up[1] - forward[1] * up[0]};  // forward × up: points right
  east = (1.0 / norm(east)) * east;
  const Vec3 north{up[1] * east[2] - up[2] * east[1], up[2] * east[0] - up[0] * east[2],
                   up[0] * east[1] - up[1] * east[0]};
  Mat3 r;  // device → world, rows are the world axes in device coordinates
  for (int c = 0; c < 3; ++c) {
    r(0, c) = east[static_cast<std::size_t>(c)];
    r(1, c) = north[static_cast<std::size_t>(c)];
    r(2, c) = up[static_cast<std::size_t>(c)];
  }
  const auto& b = sim.truth.gyro_bias_rad_s;
  auto heading = [&](const Mat3& m) {
    const Vec3 f = m * forward;
    return std::atan2(f[0], f[1]);
  };
  double previous = heading(r), total = 0;
  for (std::size_t i = 1; i < s.gyroscope.size() && s.gyroscope.t[i] <= until; ++i) {
    const double dt = s.gyroscope.t[i] - s.gyroscope.t[i - 1];
    const Vec3 w{0.5 * (s.gyroscope.x[i] + s.gyroscope.x[i - 1]) - b[0],
                 0.5 * (s.gyroscope.y[i] + s.gyroscope.y[i - 1]) - b[1],
                 0.5 * (s.gyroscope.z[i] + s.gyroscope.z[i - 1]) - b[2]};
    const double angle = norm(w) * dt;
    if (angle > 0) {  // Rodrigues: the exact rotation for a constant rate over the interval
      const Vec3 k = (1.0 / norm(w)) * w;
      const double c = std::cos(angle), sn = std::sin(angle), v = 1 - c;
      const Mat3 d{{c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * sn, k[0] * k[2] * v + k[1] * sn,
                    k[1] * k[0] * v + k[2] * sn, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * sn,
                    k[2] * k[0] * v - k[1] * sn, k[2] * k[1] * v + k[0] * sn, c + k[2] * k[2] * v}};
      r = r * d;
    }
    const double now = heading(r);
    total += std::remainder(now - previous, 2 * kPi);
    previous = now;
  }
  return total / kDegree;
}

double truth_heading_change(const Truth& t, double until) {
  double total = 0;
  for (std::size_t i = 1; i < t.path.size() && t.path[i].t <= until; ++i)
    total += std::remainder(t.path[i].heading_deg - t.path[i - 1].heading_deg, 360.0);
  return total;
}

TEST(SimSimulator, GyroscopeIntegratesToTheTruthHeadingChange) {
  for (const char* placement : {"belt", "hand"}) {
    const Simulation& sim = cached("loop", placement);
    const Vec3 forward = std::string(placement) == "belt" ? Vec3{0, 0, -1} : Vec3{0, 1, 0};
    const double end = sim.truth.still.back().second - 0.5;
    const double truth = truth_heading_change(sim.truth, end);
    // The spin and three right-angle corners (the walker returns facing the fourth side).
    EXPECT_NEAR(truth, 360 + 270, 3) << placement;
    EXPECT_NEAR(integrated_heading_change(sim, end, forward), truth, 1.0) << placement;
    // Walking on the third side, at a foot strike (where the pelvis swing passes through zero).
    const double walking = sim.truth.steps.at(sim.truth.steps.size() * 6 / 10).t;
    EXPECT_NEAR(integrated_heading_change(sim, walking, forward),
                truth_heading_change(sim.truth, walking), 1.0)
        << placement;
  }
}

TEST(SimSimulator, LoopHasControlPointsAtTheStartAndTheReturn) {
  const Simulation& sim = cached("loop");
  const auto& cps = sim.session.control_points;
  ASSERT_EQ(cps.size(), 3u);
  EXPECT_EQ(cps.front().name, "S");
  EXPECT_EQ(cps.back().name, "S");
  EXPECT_NEAR(cps.front().lat, 46.5197, 1e-12);
  EXPECT_NEAR(cps.front().lon, 6.6323, 1e-12);
  EXPECT_NEAR(cps.back().lat, cps.front().lat, 1e-12);
  EXPECT_NEAR(cps.back().lon, cps.front().lon, 1e-12);
  EXPECT_NEAR(cps.front().t, 15 + 8 + 3, 1e-9);  // still, spin, settle
  EXPECT_NEAR(cps.back().t, sim.truth.steps.back().t, 1e-9);
  EXPECT_GT(cps[1].t, cps.front().t + 100);
}

TEST(SimSimulator, StandingHasNoSteps) {
  const Simulation& sim = cached("standing");
  EXPECT_TRUE(sim.truth.steps.empty());
  EXPECT_NEAR(sim.truth.duration_s, 180, 1e-9);
  for (const TruthSample& p : sim.truth.path) ASSERT_EQ(p.e_m, 0);
  // The handling moves the device: the still periods leave it out.
  ASSERT_EQ(sim.truth.still.size(), 4u);
  EXPECT_LT(sim.truth.still[0].second, 60);
  EXPECT_GT(sim.truth.still[1].first, 60 + 3 + 8);
}

// A plain detector: peaks of the acceleration norm above g + 1.5 m/s², 0.3 s apart at least.
int count_peaks(const engine::Vec3Series& a) {
  int peaks = 0;
  double last = -1;
  for (std::size_t i = 1; i + 1 < a.size(); ++i) {
    auto magnitude = [&](std::size_t k) {
      return std::sqrt(a.x[k] * a.x[k] + a.y[k] * a.y[k] + a.z[k] * a.z[k]);
    };
    const double m = magnitude(i);
    if (m > 9.81 + 1.5 && m >= magnitude(i - 1) && m > magnitude(i + 1) && a.t[i] - last > 0.3) {
      ++peaks;
      last = a.t[i];
    }
  }
  return peaks;
}

TEST(SimSimulator, AccelerometerShowsOnePeakPerStep) {
  for (const char* placement : {"belt", "hand"}) {
    const Simulation& sim = cached("straight", placement);
    const int peaks = count_peaks(sim.session.accelerometer);
    const auto steps = static_cast<int>(sim.truth.steps.size());
    EXPECT_NEAR(peaks, steps, 3) << placement;
  }
  EXPECT_EQ(count_peaks(cached("standing").session.accelerometer), 0);
}

TEST(SimSimulator, DisturbedStreetHasDisturbances) {
  const Simulation& sim = cached("disturbed-street");
  const auto& d = sim.truth.disturbed;
  ASSERT_GE(d.size(), 4u);  // cars at 40–46, 110, 205, 250 m and the tram rails
  for (const auto& [a, b] : d) {
    EXPECT_LT(b - a, 20) << a;  // local: a few metres of walking each
    EXPECT_GT(a, sim.truth.still.front().second);
  }
  // The magnetometer magnitude really moves there: tens of µT.
  const engine::Vec3Series& m = sim.session.magnetometer;
  auto magnitude = [&](std::size_t i) {
    return std::sqrt(m.x[i] * m.x[i] + m.y[i] * m.y[i] + m.z[i] * m.z[i]);
  };
  double quiet = 0, loud = 0;
  int n = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m.t[i] < sim.truth.still.front().second) {
      quiet += magnitude(i);
      ++n;
    }
  }
  quiet /= n;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (const auto& [a, b] : d)
      if (m.t[i] >= a && m.t[i] <= b) loud = std::max(loud, std::abs(magnitude(i) - quiet));
  EXPECT_GT(loud, 10);
  EXPECT_TRUE(cached("straight").truth.disturbed.empty());
}

TEST(SimSimulator, IntermittentGnssHasLongOutages) {
  const auto start = std::chrono::steady_clock::now();
  ScenarioOptions o;
  o.seed = 9;
  const Simulation sim = simulate("intermittent-gnss", o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("simulate(\"intermittent-gnss\"): %.3f s, %zu accelerometer samples\n", seconds,
              sim.session.accelerometer.size());
  const Truth& t = sim.truth;
  EXPECT_NEAR(t.duration_s, 1200, 90);  // ~20 minutes
  EXPECT_NEAR(t.distance_m, 1510, 15);
  ASSERT_GE(t.gnss_outages.size(), 3u);
  double longest = 0;
  for (const auto& [a, b] : t.gnss_outages) longest = std::max(longest, b - a);
  EXPECT_GT(longest, 180);  // minutes without a fix
  // No fix falls in an outage.
  for (const double f : sim.session.gnss.t)
    for (const auto& [a, b] : t.gnss_outages) ASSERT_FALSE(f >= a && f <= b) << f;
  // Ground rises 8 m mid-route: the barometer sees it (0.12 hPa/m).
  const auto& p = sim.session.barometer.pressure_hpa;
  const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
  EXPECT_NEAR(*hi - *lo, 8 * 0.117, 0.15);
}

TEST(SimSimulator, GnssErrorsMatchTheReportedAccuracy) {
  const Simulation& sim = cached("loop");
  const engine::Session& s = sim.session;
  const Truth& t = sim.truth;
  // Back to the tangent plane with the local radii (metre-level accuracy suffices here).
  const double m_per_deg_lat = 111132.954 - 559.822 * std::cos(2 * t.lat0 * kDegree);
  const double m_per_deg_lon = 111412.84 * std::cos(t.lat0 * kDegree);
  double normalised = 0;
  for (std::size_t i = 0; i < s.gnss.size(); ++i) {
    const auto k = static_cast<std::size_t>(std::lround(s.gnss.t[i] * 10));
    const TruthSample& truth = t.path.at(std::min(k, t.path.size() - 1));
    const double de = (s.gnss.lon[i] - t.lon0) * m_per_deg_lon - truth.e_m;
    const double dn = (s.gnss.lat[i] - t.lat0) * m_per_deg_lat - truth.n_m;
    normalised += (de * de + dn * dn) / std::pow(s.gnss.h_acc_m[i] / 1.515, 2);
    ASSERT_GE(s.gnss.h_acc_m[i], 3);
    ASSERT_LE(s.gnss.h_acc_m[i], 6);
  }
  normalised /= 2.0 * static_cast<double>(s.gnss.size());
  // Errors are correlated over 30 s: about 10 independent draws in this loop.
  EXPECT_GT(normalised, 0.3);
  EXPECT_LT(normalised, 2.5);
}

TEST(SimSimulator, StoredCalibrationIsTheTruth) {
  ScenarioOptions o;
  o.store_calibration = true;
  const Simulation sim = simulate("straight", o);
  ASSERT_TRUE(sim.session.calibration.gyro_bias_rad_s);
  EXPECT_EQ(*sim.session.calibration.gyro_bias_rad_s, sim.truth.gyro_bias_rad_s);
  EXPECT_EQ(*sim.session.calibration.mag_offset_ut, sim.truth.hard_iron_ut);
  // soft_iron · stored inverse = identity
  const auto& inv = *sim.session.calibration.mag_soft_iron;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (int k = 0; k < 3; ++k)
        v += sim.truth.soft_iron[static_cast<std::size_t>(3 * r + k)] *
             inv[static_cast<std::size_t>(3 * k + c)];
      EXPECT_NEAR(v, r == c ? 1 : 0, 1e-12);
    }
  EXPECT_FALSE(cached("straight").session.calibration.gyro_bias_rad_s);
}

}  // namespace
}  // namespace traverse::sim
