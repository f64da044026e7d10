#pragma once
// What a walk says about its building's walls, for the walks that come after it. The grid
// (building_grid.hpp) learnt from one walk carries the compass's mean error along its corridors
// (trial 03 of the IPIN museum says 52°; the walls of its landmark polylines are at 69.9°), but
// the sessions stored in one building were walked along other corridors, at other times, often
// with other phones: their errors differ, and their straight stretches pooled find the walls
// (any 12 of the museum's 13 recordings: 69.6–72.0°; tests/e2e/ipin_walls_test.cpp).
//
// A walk's evidence is the sum, over its straight steps, of the step length times e^{4iα}
// (four-fold: the walls at G, G + 90°, 180° and 270° are one direction); pooled evidence is the
// sum of the walks'. A walk that went straight along no wall, or along walls its compass saw
// bent, adds a short or a scattered vector and weighs little.
#include <optional>
#include <vector>

#include "engine/step.hpp"

namespace traverse::engine {

struct WallEvidenceSettings {
  int straight_steps = 3;          // a step is straight when this many steps before and after …
  double straight_deg = 8.0;       // … keep within this of its azimuth
  int min_sessions = 3;            // a grid is learnt from this many walks at least, …
  double min_straight_m = 150;     // … this much straight walking, …
  double min_concentration = 0.6;  // … and this agreement (|Σ w e^{4iα}| / Σ w)
};

struct WallEvidence {
  double c = 0, s = 0;    // Σ w cos 4α, Σ w sin 4α (w: step length, m)
  double straight_m = 0;  // Σ w
  int sessions = 0;

  void add(double azimuth_rad, double length_m);
  void merge(const WallEvidence& other);
  // |Σ w e^{4iα}| / Σ w: 1 when every straight step is along a wall, 0 when they spread evenly.
  double concentration() const;
  double azimuth_deg() const;  // the walls' azimuth, in [0, 90)
};

// The evidence of one walk (its decided azimuths: post-processed ones where there are).
WallEvidence wall_evidence(const std::vector<Step>& steps, const WallEvidenceSettings& = {});

// The walls' azimuth, when the pooled evidence is strong enough to be trusted.
std::optional<double> learnt_grid_azimuth_deg(const WallEvidence& pooled,
                                              const WallEvidenceSettings& = {});

}  // namespace traverse::engine
