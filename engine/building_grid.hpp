#pragma once
// The building's grid (heuristic drift elimination, after Borenstein, Ojeda and Kwanmuang,
// "Heuristic reduction of gyro drift in IMU-based personnel tracking systems", 2009). Inside
// buildings, and in towns laid out on a grid, people walk most straight stretches along one of
// four directions: the walls' azimuth G and G + 90°, 180°, 270°. Where a stretch of walking is
// straight and its azimuth is near one of them, the grid direction measures the walking azimuth
// to a few degrees, whatever the magnetic field does; it removes the slow drift that a disturbed
// compass and a biased gyroscope leave between known points.
//
// The grid is given by whoever knows the building (a floor plan, a GIS layer). Learning it from
// the walk itself was tried: the learnt azimuth is the compass's mean over the walk, so it
// carries the compass's bias in a disturbed building, and it made the IPIN 2023 recordings worse
// (docs/tuning.md).
//
// The settings are tuned on those recordings with the museum's wall azimuth (69.5°) given: a
// wide capture angle, because the compass there is often 10–20° off, and a strict straightness
// test on stride means, because a step on the turn snapped to the wrong wall is worse than no grid
// at all.
#include <optional>

namespace traverse::engine {

struct BuildingGridSettings {
  double straight_deg = 3.0;  // change of the stride-mean gyro azimuth, at most, …
  int straight_steps = 3;     // … over this many steps before
  double capture_deg = 20.0;  // a straight step this near a grid direction is aligned to it
  double sigma_deg = 4.0;     // the grid direction as a measurement of the walking azimuth
};

// Whether the walk is going straight, from the gyroscope azimuth of the last few steps.
struct StraightWalk {
  static constexpr int kMax = 16;
  double psi[kMax] = {};
  int count = 0;

  // The gyro azimuth at one step (rad, unwrapped); true if the mean over the last two steps (a
  // stride: the body swings to alternate sides) is within `tolerance_rad` of each of the
  // `steps` stride means before it.
  bool update(double psi_g, int steps, double tolerance_rad);
};

struct BuildingGrid {
  BuildingGridSettings settings;
  double azimuth_rad = 0;  // in [0, π/2)
  int aligned_steps = 0;

  void set_azimuth(double rad);
  bool known() const { return known_; }
  // The grid direction nearest to `azimuth_rad`, if within the capture angle.
  std::optional<double> snap(double azimuth_rad) const;

 private:
  bool known_ = false;
};

}  // namespace traverse::engine
