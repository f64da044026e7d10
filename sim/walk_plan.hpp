#pragma once
// The walk as a sequence of steps (the occurrential view, seed §2): each step has a frequency, a
// length from the walker's model L = a + b f plus natural variation, and a direction. Corners are
// spread over 2–4 steps; every leg ends exactly on its waypoint. Legs may also be walked
// backwards, sideways or on stairs, and the walker may turn on the spot in small steps that do
// not displace them.
#include <string>
#include <utility>
#include <vector>

#include "sim/heading_profile.hpp"
#include "sim/random.hpp"
#include "sim/script.hpp"

namespace traverse::sim {

// Seed §2: for a given frequency the step length is constant, the natural variation is normal
// with a variance inversely proportional to the frequency; Table 1 gives σ ≈ 2–8 cm (mean 5 cm)
// at normal pace.
struct StepModel {
  double a_m = 0.24, b_m_per_hz = 0.28;       // L = a + b f
  double sigma_ref_m = 0.05, f_ref_hz = 1.8;  // σ at the reference frequency
  double frequency_min_hz = 1.6, frequency_max_hz = 2.1;

  double length(double f) const { return a_m + b_m_per_hz * f; }
  double sigma(double f) const;  // σ² = σ_ref² f_ref / f
};

// A stair: rise and going (horizontal depth) of one step, within the usual 16–20 cm × 26–32 cm
// (the seed's §6 quotes 16.25–19.6 cm of step height).
inline constexpr double kStairRiseM = 0.17, kStairGoingM = 0.29;

struct PlannedStep {
  int index = 0;
  double t_begin = 0, t_end = 0;  // t_end is the foot strike
  double e0_m = 0, n0_m = 0, e1_m = 0, n1_m = 0;
  double length_m = 0, frequency_hz = 0;
  double azimuth_rad = 0;  // direction of the displacement, unwrapped (turning: the facing)
  engine::MotionType motion = engine::MotionType::forward;
  double facing_rad = 0;      // the body's heading during the step, unwrapped
  double h0_m = 0, h1_m = 0;  // height gained on stairs (above the ground profile), begin / end
  double amplitude = 1;       // gait intensity of this step (natural step-to-step variation)
  double distance_m = 0;      // walked distance at the end of the step
  bool bout_first = false, bout_last = false;  // first / last step of a walking bout
};

struct Arrival {  // the walker reached a waypoint
  std::string name;
  double t = 0, e_m = 0, n_m = 0;
  bool control_point = false;
};

struct Ride {  // an elevator: the walker stands while the height changes smoothly
  double t_start = 0, duration_s = 0, height_m = 0;
};

struct WalkPlan {
  std::vector<PlannedStep> steps;
  std::vector<Ride> rides;
  std::vector<HeadingKnot> heading;
  std::vector<std::pair<double, double>> bouts;  // walking [first step begin, last step end]
  std::vector<std::pair<double, double>> still;  // standing, device untouched
  std::vector<Arrival> arrivals;
  double duration_s = 0;
  double distance_m = 0;
};

// Seconds after the last foot strike of a bout during which the body is still settling.
inline constexpr double kSettleS = 1.0;

WalkPlan plan_walk(const Script& script, const StepModel& model, Random& random);

}  // namespace traverse::sim
