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
//         x right, y forward, z up (forward_axis "+y");
//   pocket: upside down in a front trouser pocket, screen against the thigh: x left, y down,
//         z backwards (forward_axis "-z"); it turns with the thigh;
//   back-pocket: upright in a back trouser pocket, screen against the body: x left, y up,
//         z forwards (forward_axis "+z"); it turns with the thigh;
//   swinging-hand: in a hand hanging at the side, top edge forward, screen towards the leg:
//         x up, y forward, z left (forward_axis "+y"); it swings with the arm;
//   bag: upright in a shoulder bag at the hip, screen towards the body: x backwards, y up,
//         z left (forward_axis "-x"); it swings a little on the strap.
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
  // A device carried on a swinging limb (a thigh, an arm, a bag's strap) turns about the joint,
  // in the sagittal plane, by ±limb_swing_deg once a stride, and moves on the lever arm from the
  // joint down to it. Phase 0: the limb forward at the foot strikes that end the odd-numbered
  // steps (a thigh on that foot's side); π: backward then (an arm on that side, which swings
  // with the other leg).
  double limb_swing_deg = 0, limb_lever_m = 0, limb_phase_rad = 0;
  // … and out of the sagittal plane, a quarter of a stride later: about the forward axis
  // (a thigh's abduction–adduction) and about the vertical (its rotation).
  double limb_roll_deg = 0, limb_yaw_deg = 0;
};

// "belt", "hand", "pocket", "back-pocket", "swinging-hand" or "bag", else invalid_argument.
Placement placement_named(std::string_view name);
const std::vector<std::string>& placement_names();

struct GaitPhase {
  bool active = false;
  int step = 0;  // index of the step in progress (or settling after)
  engine::MotionType motion = engine::MotionType::forward;  // of that step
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
  double limb_angle(double t) const;                  // the limb's swing forwards, rad
  Vec3 limb_offset(double t) const;                   // joint to device, world frame, m
  Vec3 limb_acceleration(double t) const;             // of the device on the lever, m/s²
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
