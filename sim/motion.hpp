#pragma once
// The walker and the device as continuous functions of time: where they are, how the device is
// turned, its specific force and angular velocity. Sensors sample these on their own clocks.
//
// Frames: the world is east-north-up at the start. The body frame is forward-left-up with the
// walking heading ψ (clockwise from true north). The device frame is Android's (x right, y up the
// screen, z out of the screen), mounted on the body by the placement:
//   belt: upright on the belt, screen against the body: x right, y up, z backwards
//         (forward_axis "-z");
//   hand: held flat in front, screen up, top edge forward and raised ~20° towards the face:
//         x right, y forward, z up (forward_axis "+y").
#include <string>
#include <string_view>
#include <vector>

#include "sim/rotation.hpp"
#include "sim/script.hpp"
#include "sim/walk_plan.hpp"

namespace traverse::sim {

struct Placement {
  std::string name, forward_axis;
  Mat3 mount;                    // device axes in body coordinates (columns)
  double device_height_m = 1.0;  // above the ground
  double nominal_pitch_deg = 0;  // top edge / forward axis raised
  double vertical_gain = 1, forward_gain = 1, lateral_gain = 1;  // of the body's gait acceleration
  double gait_yaw_deg = 0, gait_pitch_deg = 0, gait_roll_deg = 0;  // oscillation amplitudes
  double hand_sway_deg = 0;  // slow wandering of a hand-held device while walking
};

Placement placement_named(std::string_view name);  // "belt" or "hand", else invalid_argument

struct GaitPhase {
  bool active = false;
  int step = 0;                             // index of the step in progress (or settling after)
  MotionType motion = MotionType::forward;  // of that step
  double u = 0;  // phase within the step, 0 at its begin, 1 at its foot strike
  double frequency_hz = 0;
  double ramp = 0;      // 0 standing, 1 walking: in over the first step, out after the last
  double envelope = 0;  // ramp times the step's gait intensity
  double speed_mps = 0;
};

class Motion {
 public:
  Motion(WalkPlan plan, Placement placement, std::vector<Handling> handling, double hill_m,
         double misalignment_deg, double gravity_m_s2, Random& random);

  const WalkPlan& plan() const { return plan_; }
  const Placement& placement() const { return placement_; }
  double duration() const { return plan_.duration_s; }
  double gravity() const { return gravity_; }

  Vec3 position(double t) const;         // the walker: east, north, ground height above the start
  Vec3 device_position(double t) const;  // the device: east, north, up
  Vec3 velocity(double t) const;         // of the walker, horizontal average over the step
  double heading(double t) const { return heading_.azimuth(t); }  // walking heading, rad
  GaitPhase gait(double t) const;

  Mat3 attitude(double t) const;          // device → world
  Vec3 angular_velocity(double t) const;  // of the device frame, in the device frame, rad/s
  Vec3 specific_force(double t) const;    // in the device frame, m/s² (at rest: +g upwards)

 private:
  struct Angles {
    double yaw, pitch_up, roll;  // radians
  };
  Angles angles(double t) const;
  double handled(const Handling& h, double t) const;  // 0..1
  double lift_acceleration(double t) const;           // m/s², upwards
  double hand_intensity(double t) const;              // 0 standing .. 1 walking, smooth
  double ground_height(double distance_m) const;
  double ride_height(double t) const;        // elevator rides so far, m
  double ride_acceleration(double t) const;  // m/s², upwards
  double distance_at(double t) const;

  WalkPlan plan_;
  Placement placement_;
  std::vector<Handling> handling_;
  HeadingProfile heading_;
  double hill_m_, misalignment_rad_, gravity_;
  std::vector<double> step_begins_;
  struct Wave {
    double amplitude_rad, frequency_hz, phase_rad;
    double at(double t) const;
  };
  std::vector<Wave> sway_yaw_, sway_pitch_, sway_roll_;  // standing body sway
  std::vector<Wave> hand_yaw_, hand_pitch_, hand_roll_;  // hand wandering while walking
};

}  // namespace traverse::sim
