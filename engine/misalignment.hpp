#pragma once
// The misalignment between the declared forward axis and the walking direction (seed §4.2,
// "non-aligned sensors"). Walking surges the body forwards and backwards at every step, more than
// it sways it sideways, so the principal axis of the horizontal acceleration, seen in the
// device's levelled frame, is the walking direction. Its angle from the levelled forward axis is
// the misalignment (up to 180°: the solution nearer the declared axis is taken, so the declared
// axis must be right to within ±90°). The statistics decay slowly, so that a phone moved from
// the hand to a pocket is followed within a minute of walking.
#include <optional>

namespace traverse::engine {

struct MisalignmentSettings {
  double memory_s = 60.0;        // time constant of the statistics, of walking
  double min_walking_s = 10.0;   // before this, no estimate
  double confident_ratio = 4.0;  // principal / minor variance: the axis is well defined
  double usable_ratio = 1.5;     // below this there is no preferred axis at all
};

struct MisalignmentEstimator {
  MisalignmentSettings settings;
  // Exponentially weighted second moments of (forward, right) horizontal acceleration.
  double s_ff = 0, s_rr = 0, s_fr = 0;
  double walking_s = 0;

  // One accelerometer sample while walking: the horizontal acceleration (gravity removed) along
  // the levelled forward axis and to its right, m/s², and the time since the previous sample.
  void add(double a_forward, double a_right, double dt_s);

  // Clockwise angle from the levelled forward axis to the walking direction, rad, in (−π/2, π/2].
  std::optional<double> estimate_rad() const;
  // Principal to minor variance ratio (1: no preferred axis).
  double axis_ratio() const;
  bool confident() const;
  bool usable() const;  // an axis at all (used where the declared axis is only a rough guess)
};

}  // namespace traverse::engine
