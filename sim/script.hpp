#pragma once
// What a scenario says happens: where the walker goes, where they stop, what disturbs the
// compass, where satellites are visible. The walk planner and the sensors turn it into samples.
#include <string>
#include <vector>

#include "engine/motion_type.hpp"
#include "sim/disturbance.hpp"

namespace traverse::sim {

struct Waypoint {  // local tangent plane at the start, metres
  double e_m = 0, n_m = 0;
  std::string name;
  double stop_s = 0;           // standing still here before walking on
  double elevator_m = 0;       // then an elevator ride of this height (up > 0) ...
  double elevator_s = 12;      // ... lasting this long, standing, doors shut
  bool control_point = false;  // a surveyed mark: becomes a Session control point
  bool gnss = false;           // satellites visible within Script::gnss_radius_m of it
  // How the leg to this waypoint is walked: forward, backward, side_left, side_right,
  // stairs_up or stairs_down (one stair of kStairRiseM per step). The walker faces so that the
  // motion leads to the waypoint; other than forward, a change of facing is a turn on the spot
  // before the leg.
  engine::MotionType motion = engine::MotionType::forward;
  double turn_deg = 0;       // on arrival, after stop_s: a turn on the spot in small steps
  double turn_settle_s = 1;  // standing after that turn
};

// The device picked up, tilted and put back: rise, hold, fall (quintic ease, C²).
struct Handling {
  double t_s = 0, rise_s = 1.5, hold_s = 5;
  double pitch_deg = 0, roll_deg = 0, yaw_deg = 0;  // added to the device attitude while held
  double lift_m = 0;                                // raised by this much while held
  double end_s() const { return t_s + 2 * rise_s + hold_s; }
};

struct Script {
  std::string name, description;
  double still_s = 15;              // standing still at the start (gyro bias)
  double initial_azimuth_deg = 0;   // facing this way while standing
  double spin_deg = 0, spin_s = 0;  // a turn on the spot after the still period
  double settle_s = 0;              // standing after the spin
  std::vector<Waypoint> route;      // route[0] is the start; a single waypoint: no walking
  double final_still_s = 5;
  std::vector<Handling> handling;
  std::vector<Dipole> disturbances;
  double hill_m = 0;            // ground height at mid-route (a sin² profile along the walk)
  bool gnss_everywhere = true;  // otherwise only near waypoints marked gnss
  double gnss_radius_m = 25;
  double h_acc_min_m = 3, h_acc_max_m = 6;
};

}  // namespace traverse::sim
