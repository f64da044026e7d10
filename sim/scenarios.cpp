#include "sim/scenarios.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/rotation.hpp"

namespace traverse::sim {

namespace {

Waypoint at(double e, double n, std::string name) {
  return Waypoint{e, n, std::move(name)};
}

// Standing still (the gyroscope bias), then a turn on the spot (the compass calibration), then
// settling, facing `azimuth_deg`.
Script calibrated_start(double still_s, double azimuth_deg) {
  Script s;
  s.still_s = still_s;
  s.initial_azimuth_deg = azimuth_deg;
  s.spin_deg = 360;
  s.spin_s = 8;
  s.settle_s = 3;
  return s;
}

// A leg walked with a given motion, then a pause.
Waypoint leg(double e, double n, std::string name, engine::MotionType motion, double stop_s) {
  Waypoint w = at(e, n, std::move(name));
  w.motion = motion;
  w.stop_s = stop_s;
  return w;
}

Script straight() {
  Script s;
  s.still_s = 15;
  s.initial_azimuth_deg = 62;
  const double a = 62 * kDegree;
  s.route = {at(0, 0, "start"), at(200 * std::sin(a), 200 * std::cos(a), "end")};
  return s;
}

Script glance_and_walk() {
  // The phone taken out of the pocket for a glance and put back while the walk starts: the
  // walk's first strides come with the device turned over, then with its carrier's swing.
  Script s = straight();
  const double a = 62 * kDegree;
  s.route.back() = at(60 * std::sin(a), 60 * std::cos(a), "end");
  s.handling = {{13.2, 0.6, 1.2, 100, 30, 10, 0.4}};  // back in as the first step is made
  return s;
}

Script loop() {
  // A 120 m × 80 m block rotated 20° from north, walked clockwise: all four directions.
  Script s = calibrated_start(15, 20);
  const double legs[4][2] = {{20, 120}, {110, 80}, {200, 120}, {290, 80}};
  s.route = {at(0, 0, "S")};
  s.route.front().control_point = true;
  double e = 0, n = 0;
  const char* names[4] = {"B", "C", "D", "S"};
  for (int i = 0; i < 4; ++i) {
    e += legs[i][1] * std::sin(legs[i][0] * kDegree);
    n += legs[i][1] * std::cos(legs[i][0] * kDegree);
    s.route.push_back(at(e, n, names[i]));
  }
  s.route.back().e_m = s.route.back().n_m = 0;  // closed exactly
  s.route[2].control_point = s.route[4].control_point = true;
  return s;
}

Script disturbed_street() {
  // A 320 m street with a 20° bend; parked cars 2–2.5 m to the side and tram rails crossing it.
  // the walker calibrates the compass first, clear of the cars
  Script s = calibrated_start(12, 75);
  const double a1 = 75 * kDegree, a2 = 95 * kDegree;
  const double be = 160 * std::sin(a1), bn = 160 * std::cos(a1);
  s.route = {at(0, 0, "start"), at(be, bn, "bend"),
             at(be + 160 * std::sin(a2), bn + 160 * std::cos(a2), "end")};
  // A point `along` metres down the street, `left` metres to its left, `up` above the ground.
  auto street = [&](double along, double left, double up) {
    const double az = along < 160 ? a1 : a2;
    const double base_e = along < 160 ? along * std::sin(a1) : be + (along - 160) * std::sin(a2);
    const double base_n = along < 160 ? along * std::cos(a1) : bn + (along - 160) * std::cos(a2);
    return Vec3{base_e - left * std::cos(az), base_n + left * std::sin(az), up};
  };
  // Cars: induced and remanent magnetisation, mostly vertical, 150–250 µT·m³ (tens of µT when
  // passing at 2 m, under 2 µT at 5 m).
  const struct {
    double along, left;
    Vec3 moment;
  } cars[] = {{40, -2.0, {40, -60, -180}},
              {45.5, -2.0, {-70, 30, -150}},
              {110, -2.2, {90, 50, -200}},
              {205, 2.5, {-50, -90, -170}},
              {250, -2.0, {60, 40, -220}}};
  for (const auto& c : cars) s.disturbances.push_back({street(c.along, c.left, 0.6), c.moment});
  // Tram rails across the street at 185 m: two steel rails 1.435 m apart, magnetised along
  // their length, as a row of dipoles every metre.
  const double rail_az = a2 + kPi / 2;
  for (double rail : {184.28, 185.72})
    for (double across = -12; across <= 12; across += 1.0)
      s.disturbances.push_back(
          {street(rail, across, 0.0), {8 * std::sin(rail_az), 8 * std::cos(rail_az), -4}});
  s.h_acc_min_m = 4;
  s.h_acc_max_m = 8;
  return s;
}

Script standing() {
  Script s;
  s.still_s = 180;
  s.initial_azimuth_deg = 140;
  s.final_still_s = 0;
  s.route = {at(0, 0, "here")};
  s.handling = {{60, 1.5, 8, 25, 5, 15, 0.15},
                {120, 1.2, 4, -10, -20, -10, 0.05},
                {150, 2.0, 2, 8, 0, 30, 0.0}};
  return s;
}

Script intermittent_gnss() {
  // A city walk of 1.5 km on a street grid; satellites only at open crossroads.
  Script s = calibrated_start(20, 0);
  s.route = {at(0, 0, "W0"),     at(0, 200, "W1"),   at(150, 200, "W2"), at(150, 320, "W3"),
             at(350, 320, "W4"), at(350, 140, "W5"), at(450, 140, "W6"), at(450, -10, "W7"),
             at(400, -60, "W8"), at(180, -60, "W9"), at(180, 60, "W10")};
  for (int i : {0, 3, 6, 9, 10}) s.route[static_cast<std::size_t>(i)].gnss = true;
  s.route[3].stop_s = 20;  // waiting at a crossing
  s.route[9].stop_s = 25;
  s.gnss_everywhere = false;
  s.gnss_radius_m = 25;
  s.h_acc_min_m = 3;
  s.h_acc_max_m = 8;
  s.hill_m = 8;
  return s;
}

Script hour() {
  // An hour's walk for the server's benchmarks: five rounds of a 1 km block with GNSS all along
  // and a slight hill, the size of a long field session (about 6,000 steps at 100 Hz).
  Script s = calibrated_start(20, 0);
  s.route = {at(0, 0, "R0")};
  for (int round = 1; round <= 5; ++round) {
    const std::string r = std::to_string(round);
    s.route.push_back(at(0, 300, "A" + r));
    s.route.push_back(at(200, 300, "B" + r));
    s.route.push_back(at(200, 0, "C" + r));
    s.route.push_back(at(0, 0, "D" + r));
  }
  s.route[10].stop_s = 30;  // a break half-way
  s.hill_m = 4;
  return s;
}

Script motion_patterns() {
  // Every way of moving the motion classifier tells apart (seed §2, Figure 2), facing north and
  // then south, with a second's pause between the gaits. Step counts are nominal; the walker's
  // step lengths (drawn from the seed) set the exact numbers.
  Script s;
  s.still_s = 15;
  s.initial_azimuth_deg = 0;
  const double forward = 20 * 0.74, backward = 10 * 0.6 * 0.74, side = 10 * 0.5 * 0.74;
  const double flight = 18 * 0.29;  // 18 stairs of 0.29 m going, 0.17 m rise
  const double n1 = forward, n2 = n1 - backward, n3 = n2 - flight, n4 = n3 - flight;
  s.route = {at(0, 0, "start"),
             leg(0, n1, "forward", engine::MotionType::forward, 1),
             leg(0, n2, "backward", engine::MotionType::backward, 1),
             leg(-side, n2, "side-left", engine::MotionType::side_left, 1),
             leg(0, n2, "side-right", engine::MotionType::side_right, 1),
             leg(0, n3, "stairs-top", engine::MotionType::stairs_up, 1),
             leg(0, n4, "stairs-bottom", engine::MotionType::stairs_down, 10),
             leg(0, n4 - forward, "end", engine::MotionType::forward, 0)};
  s.route[4].turn_deg = 180;  // on the spot, to face the stairs
  s.final_still_s = 5;
  // A building's stairs: indoors, no satellites (a receiver there reports the slow, biased
  // fixes of gnss_smoother.hpp's indoor case, not the outdoor walks' 3 m).
  s.gnss_everywhere = false;
  s.gnss_radius_m = 0;
  return s;
}

Script floors() {
  // Inside a building: along a corridor, two floors up the stairs (36 stairs of 17 cm: 6.12 m),
  // along the corridor above, back down two floors in the elevator, and out. The start is a
  // surveyed mark (control points are on floor 0; storeys of 3.06 m).
  Script s = calibrated_start(15, 90);
  const double flight = 36 * 0.29;
  s.route = {at(0, 0, "entrance"), leg(20, 0, "foot of the stairs", engine::MotionType::forward, 1),
             leg(20 + flight, 0, "second floor", engine::MotionType::stairs_up, 1),
             leg(20 + flight, 15, "elevator", engine::MotionType::forward, 2),
             leg(20 + flight - 25, 15, "exit", engine::MotionType::forward, 0)};
  s.route.front().control_point = true;
  s.route[3].elevator_m = -2 * 3.06;
  s.gnss_everywhere = false;  // indoors
  s.gnss_radius_m = 0;
  s.final_still_s = 5;
  return s;
}

Script stairs_down() {
  // The seed's Figure 6: two floors down the stairs, 46 stairs of 17 cm (7.82 m), two flights
  // with a landing, then along the corridor below.
  Script s = calibrated_start(15, 0);
  const double flight = 23 * 0.29;
  s.route = {at(0, 0, "top"), leg(0, 10, "stairs", engine::MotionType::forward, 1),
             leg(0, 10 + flight, "landing", engine::MotionType::stairs_down, 1),
             leg(0, 10 + 2 * flight, "floor -2", engine::MotionType::stairs_down, 1),
             leg(20, 10 + 2 * flight, "corridor", engine::MotionType::forward, 0)};
  s.route.front().control_point = true;
  s.gnss_everywhere = false;
  s.gnss_radius_m = 0;
  return s;
}

Script slope() {
  // A ramp walk: 150 m over a hill 5 m high (sin² profile: up to 10 % steep, a steep street).
  Script s = calibrated_start(15, 45);
  const double a = 45 * kDegree;
  s.route = {at(0, 0, "foot"), at(150 * std::sin(a), 150 * std::cos(a), "far foot")};
  s.route.front().control_point = true;
  s.hill_m = 5;
  return s;
}

Script late_control_point() {
  // Issue 27's altitude finding: the walk starts where no height is known and reaches its only
  // control point, a survey mark with its height, after 130 m (about 100 s at 1.3 m/s). The
  // street rises 3 m and falls again (sin², at most 5 %: an ordinary street), so that a true
  // climb is there to be kept while the datum changes. No GNSS: the mark alone places the walk.
  Script s = calibrated_start(15, 30);
  const double a1 = 30 * kDegree, a2 = 120 * kDegree;
  const double ce = 80 * std::sin(a1), cn = 80 * std::cos(a1);
  const double me = ce + 50 * std::sin(a2), mn = cn + 50 * std::cos(a2);
  s.route = {at(0, 0, "start"), at(ce, cn, "corner"), at(me, mn, "survey mark"),
             at(me + 60 * std::sin(a1), mn + 60 * std::cos(a1), "end")};
  s.route[2].control_point = true;
  s.hill_m = 3;
  s.gnss_everywhere = false;
  s.gnss_radius_m = 0;
  return s;
}

Script hillside() {
  // Issue 27's outdoor walk: 385 m up a hillside street, across it and 385 m back down the other
  // pavement (776 m), with GNSS all along at 1 Hz (h_acc 3–5 m: σ ≈ 2.6 m an axis). The hill is
  // 25 m high (sin² profile: up to 10 % steep). A steel guard rail lines the uphill pavement
  // 1.5 m to the walker's left for 270 m (3½ minutes): its remanent magnetisation, across the
  // road, bends the compass by several degrees for minutes without changing the field's
  // strength much (the disturbance a tester saw leave dead reckoning 7° off).
  Script s = calibrated_start(15, 30);
  const double a = 30 * kDegree, up = 385, across = 6;
  const double ue = std::sin(a), un = std::cos(a);   // uphill unit vector
  const double re = std::cos(a), rn = -std::sin(a);  // to the walker's right going up
  s.route = {at(0, 0, "foot"), at(up * ue, up * un, "top"),
             at(up * ue + across * re, up * un + across * rn, "across"),
             at(across * re, across * rn, "foot, other side")};
  s.hill_m = 25;
  const double length = 2 * up + across;
  // A row of dipoles a metre apart, 0.7 m up (a rail's height) on the hill's ground: each a
  // metre of rail, 4.5 µT·m³ across the road and 1.5 downwards (induced by the Earth's vertical
  // field); at 1.5 m the row gives ≈ 2·4.5/1.5² = 4 µT across, 11° of a 21 µT horizontal field,
  // of which the heading filter (the gyroscope holding part of it) keeps about 7°.
  for (double along = 60; along <= 330; along += 1.0) {
    const double ground = s.hill_m * std::pow(std::sin(kPi * along / length), 2);
    s.disturbances.push_back(
        {{along * ue - 1.5 * re, along * un - 1.5 * rn, ground + 0.7}, {4.5 * re, 4.5 * rn, -1.5}});
  }
  s.h_acc_min_m = 3;
  s.h_acc_max_m = 5;
  return s;
}

Script park_loop() {
  // Issue 27's partial-GNSS loop: 625 m around a block (200 m × 112.5 m, rotated 15° from north,
  // walked clockwise) with the sky open along the park (the first two sides) and hidden by tall
  // buildings along the other two, where the walk is dead reckoning only. GNSS at 1 Hz,
  // h_acc 3–5 m where visible (within 15 m of a point every 25 m along the open sides).
  Script s = calibrated_start(15, 15);
  const double legs[4][2] = {{15, 200}, {105, 112.5}, {195, 200}, {285, 112.5}};
  s.route = {at(0, 0, "S")};
  s.route.front().gnss = true;
  double e = 0, n = 0;
  const char* names[4] = {"park corner", "street corner", "canyon corner", "S"};
  for (int i = 0; i < 4; ++i) {
    const double de = std::sin(legs[i][0] * kDegree), dn = std::cos(legs[i][0] * kDegree);
    const bool open = i < 2;
    for (double d = 25; d < legs[i][1] - 1e-9; d += 25) {
      s.route.push_back(at(e + d * de, n + d * dn, ""));
      s.route.back().gnss = open;
    }
    e += legs[i][1] * de;
    n += legs[i][1] * dn;
    s.route.push_back(at(e, n, names[i]));
    s.route.back().gnss = open;
  }
  s.route.back().e_m = s.route.back().n_m = 0;  // closed exactly
  s.gnss_everywhere = false;
  s.gnss_radius_m = 15;
  s.h_acc_min_m = 3;
  s.h_acc_max_m = 5;
  return s;
}

struct Entry {
  ScenarioInfo info;
  Script (*make)();
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> e = {
      {{"straight", "200 m in a straight line after 15 s standing"}, straight},
      {{"loop",
        "a closed 400 m loop around a block, all four directions, after a turn on the spot;"
        " control points at the start, the far corner and the return"},
       loop},
      {{"disturbed-street",
        "a 320 m street past parked cars and tram rails (local fields of tens of µT), after a "
        "turn on the spot"},
       disturbed_street},
      {{"floors",
        "indoors from a surveyed mark on floor 0: two floors up the stairs, along the corridor, "
        "two floors down in the elevator"},
       floors},
      {{"stairs-down", "two floors down the stairs (7.82 m, the seed's Figure 6)"}, stairs_down},
      {{"slope", "150 m over a hill 5 m high (up to 10 % steep)"}, slope},
      {{"late-control-point",
        "190 m from a start of unknown height over a 3 m hill; the only control point, a survey "
        "mark with its height, reached after 130 m (about 100 s)"},
       late_control_point},
      {{"hillside",
        "776 m up a hillside street and back down the other pavement (25 m of climb), GNSS all "
        "along; a guard rail bends the compass for 3.5 minutes on the way up"},
       hillside},
      {{"park-loop",
        "a 625 m loop around a block, GNSS along the park (the first two sides) and none in the "
        "urban canyon along the other two"},
       park_loop},
      {{"glance-and-walk",
        "standing, the device taken out for a glance and put back as a 60 m straight walk "
        "starts"},
       glance_and_walk},
      {{"standing", "3 minutes standing with body sway, the device handled three times: no steps"},
       standing},
      {{"intermittent-gnss",
        "a 20-minute 1.5 km city walk with turns and two stops; GNSS only at the start, three "
        "crossroads and the end"},
       intermittent_gnss},
      {{"hour", "an hour's walk: five rounds of a 1 km block with GNSS all along (benchmarks)"},
       hour},
      {{"motion-patterns",
        "the eight motions of the seed's Figure 2: 20 steps forward, 10 backward, 10 side-steps "
        "left and 10 right, a 180° turn on the spot in small steps, 18 stairs up and 18 down "
        "(0.17 m each), 10 s standing, 20 steps forward"},
       motion_patterns},
  };
  return e;
}

}  // namespace

const std::vector<ScenarioInfo>& scenario_catalogue() {
  static const std::vector<ScenarioInfo> c = [] {
    std::vector<ScenarioInfo> v;
    for (const Entry& e : entries()) v.push_back(e.info);
    return v;
  }();
  return c;
}

Script scenario_script(std::string_view name) {
  std::string known;
  for (const Entry& e : entries()) {
    if (e.info.name == name) {
      Script s = e.make();
      s.name = e.info.name;
      s.description = e.info.description;
      return s;
    }
    known += (known.empty() ? "" : ", ") + e.info.name;
  }
  throw std::invalid_argument("unknown scenario \"" + std::string(name) +
                              "\"; expected one of: " + known);
}

}  // namespace traverse::sim
