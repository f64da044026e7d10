#pragma once
// Altitude, the third component (seed §6, Figure 6). The barometer gives the altitude relative to
// the start; three causes change it and each is treated its own way:
//   slope    regular and continuous: the model follows the barometer (exponential filter);
//   stairs   about ±1 m per 5 steps: each step adds ±h, h the barometric rise per step
//            normalised into [16.25, 19.6] cm, pulled back towards the barometer a little
//            every step so the sum stays consistent with it;
//   elevator pressure changes while no step is seen: the model follows the barometer, and the
//            ride is reported as an event.
// On level ground the model holds, following the barometer only slowly, so the sensor's
// resolution (0.1 hPa ≈ 1 m) does not make the altitude oscillate. Weather drift (≈ 1 hPa/h) is
// taken into a bias, at a bounded rate, while standing; while walking a slow change is ground
// (a 2 % hill climbs 90 m/h, weather at most 12 m/h).
//
// Call order: update_pressure() for every sample in time order; on_step() at each step's foot
// strike, in time order. A step may be decided up to a few seconds after pressure samples later
// than it: the filter keeps a short history (history_s) and judges the step at its own time.
//
// No barometer (no sample ever): every step is level, the altitude is 0 relative to the start
// (plus the reference once set: a flat walk) and the floor is the start floor; has_barometer()
// tells the caller the altitude is assumed, not measured.
#include <optional>
#include <string_view>
#include <vector>

#include "engine/altitude_datum.hpp"
#include "engine/fifo.hpp"

namespace traverse::engine {

// Standard atmosphere: altitude of pressure p above the level of pressure p0 (both hPa), m.
double pressure_altitude_m(double p_hpa, double p0_hpa);

enum class VerticalMode { level, slope, stairs, elevator };
std::string_view to_string(VerticalMode m);

struct ElevatorRide {
  double t_start = 0, t_end = 0;  // seconds on the input's clock
  double height_m = 0;            // positive up
};

struct StepAltitude {
  double altitude_m = 0;  // relative to the start, absolute once set_reference() was called
  VerticalMode mode = VerticalMode::level;  // what changed the altitude since the last step;
                                            // elevator: a ride came in between (or this step
                                            // falls inside one and should not be counted)
  std::optional<int> floor;                 // when the start floor is known
  double rise_m = 0;                        // this step's modelled rise (see horizontal_factor)
  double horizontal_factor = 1;             // cos(slope) = sqrt(1 − (rise/L)²), clipped

  // Which of the two altitude_m is in: the start's until set_reference(), then the ellipsoid's.
  AltitudeDatum datum = AltitudeDatum::start;
};

struct AltitudeSettings {
  double start_window_s = 1.0;  // the start level is the mean of the samples of this first second

  // Barometric altitude tracks: constant-velocity Kalman filters on the altitude, noise of a
  // sample sigma_z (0.03 hPa ≈ 0.25 m, more than a phone's white noise to cover its wander).
  double sigma_z_m = 0.3;
  double accel_psd_slow = 0.002;  // m²/s³: rate noise ≈ 0.03 m/s, reacts in ≈ 2.5 s (walking)
  double accel_psd_fast = 0.05;   // m²/s³: reacts in ≈ 1 s (elevators, end of a flight)
  double tau_rate_s = 4.0;        // smoothing of the slow rate for the slope decision
  double history_s = 10.0;        // how late a step may be judged
  double lookahead_s = 0.7;  // the fast track is read this much after the step, when already seen
  double drift_max_mps = 1.5 * 8.3 / 3600;  // weather: 1.5 hPa/h at most (8.3 m/hPa)

  // Level ↔ slope ↔ stairs.
  double level_band_m = 0.3;          // the barometer must leave the held level by this much ...
  int band_steps = 2;                 // ... for this many steps before a slope is believed
  double tau_level_s = 8.0;           // level: the held altitude follows the barometer this slowly
  double tau_slope_s = 2.0;           // slope: exponential filter of the barometer
  double slope_enter_mps = 0.03;      // ≈ 2.5 % at a walking pace of 1.2 m/s
  double slope_exit_mps = 0.015;      //
  double stairs_enter_rise_m = 0.11;  // barometric rise per step: ±1 m per 5 steps is 0.2 m,
                                      // a steep (10 %) street 0.075 m
  double stairs_exit_rise_m = 0.06;   // on the slow track; the fast one must show half of it
  double stairs_lead_m = 0.3;  // the flight has ended once the model leads the barometer so far
  double stair_rise_min_m = 0.1625;  // seed §6: step heights are normalised (Switzerland)
  double stair_rise_max_m = 0.196;
  double stairs_gain = 0.15;  // per step, towards the barometer

  // Elevator: no step for quiet_s, then a rate above ride_enter_mps for ride_sustain_s.
  double quiet_s = 2.5;  // longer than a step interval plus the step detector's delay
  double ride_enter_mps = 0.35;
  double ride_sustain_s = 1.5;
  double ride_exit_mps = 0.2;
  double ride_exit_s = 1.0;        // at rest this long ends the ride; its height is measured then
  double ride_min_height_m = 2.0;  // smaller vertical moves without steps are not rides

  // Floors: storey height, configurable per building. 3 m by default, between homes (2.7–3 m)
  // and offices (3.5–4 m); the IPIN 2023 museum's floors 0 and −2 are 5.8 m apart (2.9 m a
  // storey), and every floor there is right for storeys of 2.5 to 3.5 m. A floor changes when
  // the altitude has been beyond ±floor_band·storey of the current floor's height for
  // floor_hold_s.
  double storey_m = 3.0;
  double floor_band = 0.6;
  double floor_hold_s = 3.0;

  double min_horizontal_factor = 0.5;  // a rise above 87 % of the step length is an error
};

// Altitude and its rate from barometric altitudes (a constant-velocity Kalman filter).
struct BaroTrack {
  double h = 0, v = 0;                     // m, m/s
  double p_hh = 1, p_hv = 0, p_vv = 0.01;  // covariance

  void initialise(double h0, double var_h);
  void update(double dt, double z, double accel_psd, double sigma_z);
};

struct AltitudeFilter {
  AltitudeSettings settings;

  void update_pressure(double t, double hpa);
  StepAltitude on_step(double t, double length_m);

  bool riding() const { return riding_; }  // an elevator ride is in progress now
  bool riding_at(double t) const;          // ... or was at time t (a step decided late)
  std::vector<ElevatorRide> take_rides();  // rides completed since the last call

  void set_start_floor(int floor);
  void set_storey_height(double m) { settings.storey_m = m; }
  // From now on altitudes are absolute (above the ellipsoid): at time t (a control point, a
  // GNSS fix) the altitude was altitude_m. A later call replaces the offset.
  void set_reference(double t, double altitude_m);
  bool referenced() const { return referenced_; }
  // The start's height above the ellipsoid, once a reference gave it (NaN before): what the
  // steps relative to the start lack to be absolute.
  double start_height_m() const;

  bool has_barometer() const { return started_; }
  double altitude() const { return model_ + offset_; }  // the latest step's (or ride's)
  double weather_bias_m() const { return bias_; }       // barometric drift taken out so far
  // The barometer's own vertical rate around t (m/s, the fast track a little after t when
  // already seen): for the motion classifier, before the stairs model has caught up.
  double barometric_rate(double t) const;

 private:
  struct Sample {
    double t, h, v, v_smooth, h_fast, v_fast;  // bias removed
  };
  struct StepMark {
    double t, model;
  };
  Sample sample_at(double t) const;
  void track_ride(double t, double z);
  void update_floor(double t);

  bool seen_ = false, started_ = false;
  double p0_ = 0, t0_ = 0, origin_ = 0, start_sum_ = 0;
  int start_count_ = 0;
  double t_pressure_ = 0;
  BaroTrack slow_, fast_;
  double v_smooth_ = 0, bias_ = 0;
  Fifo<Sample> history_;

  double model_ = 0, offset_ = 0;
  bool referenced_ = false;
  VerticalMode mode_ = VerticalMode::level;
  int beyond_steps_ = 0;
  std::optional<double> t_step_;
  Fifo<StepMark> steps_;

  bool riding_ = false, ride_passed_ = false;
  std::optional<double> fast_since_, rest_since_;
  double ride_t_start_ = 0, ride_model_start_ = 0, rest_sum_ = 0;
  int rest_count_ = 0;
  double last_ride_start_ = 1, last_ride_end_ = 0;  // empty interval
  std::vector<ElevatorRide> rides_;

  std::optional<int> start_floor_, floor_;
  std::optional<double> beyond_floor_since_;
};

}  // namespace traverse::engine
