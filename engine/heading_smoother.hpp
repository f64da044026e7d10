#pragma once
// Post-processing of the heading (seed §1: "algorithms for pedestrian navigation in both
// post-processing and real-time modes"). In real time a step's azimuth can only use the compass
// seen so far; once the whole walk is there, the heading filter's estimates are smoothed
// backwards (Rauch–Tung–Striebel), so that the azimuth of the first steps also benefits from the
// compass along the rest of the walk — local disturbances average out over many places. The
// traverse is then recomputed from the smoothed azimuths with the same propagation law.
#include <vector>

#include "engine/step.hpp"

namespace traverse::engine {

// The heading filter around one step, as the real-time pass left it.
struct HeadingRecord {
  bool valid = false;   // the step's azimuth came from the filter (a gyroscope was there)
  bool starts = false;  // the filter (re)started here: nothing links it to the record before
  double psi_g = 0;     // mean gyro azimuth over the step, rad
  double offset = 0;    // added to the filter's azimuth: the misalignment, rad
  double dt = 0;        // time since the previous record, s
  double phi = 1;       // the compass error's decay since the previous record
  // The filter's state (o, b, c) and covariance (oo, ob, bb, oc, bc, cc) before the compass
  // update and after it.
  double o_pred = 0, b_pred = 0, c_pred = 0, p_pred[6] = {0, 0, 0, 0, 0, 0};
  double o = 0, b = 0, c = 0, p[6] = {0, 0, 0, 0, 0, 0};
  // Of the step's azimuth (any step, valid or not), what real-time GNSS taught, rad.
  double gnss_offset = 0;
};

// Smooths the azimuths of `steps` (aligned with `records`) and recomputes their positions and
// covariances. Steps without a valid record keep their azimuth.
void smooth_headings(std::vector<Step>& steps, const std::vector<HeadingRecord>& records);

}  // namespace traverse::engine
