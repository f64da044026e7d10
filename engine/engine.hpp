#pragma once
// The incremental core. Samples go in stream by stream, in any interleaving; steps come out as
// they are decided; memory stays bounded whatever the session's length. A whole-session
// reconstruction is this same core fed every sample (see reconstruct()).
//
//  accelerometer ─▶ still detector, gravity (attitude), step detector ─▶ step events
//  gyroscope ────▶ bias b̄, gravity, gyro azimuth ψ_g ──────────────┐
//  magnetometer ─▶ calibration, tilt compensation (Eq. 1), azimuth  ├▶ heading filter per step
//                  (Eq. 2), σ (Eq. 4), disturbance (§4.1) ──────────┘   ─▶ traverse (§5)
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/heading_smoother.hpp"
#include "engine/mag_calibration.hpp"
#include "engine/sensor.hpp"
#include "engine/session.hpp"
#include "engine/step.hpp"
#include "engine/step_length.hpp"
#include "engine/validation.hpp"
#include "engine/vec3.hpp"
#include "engine/wall_evidence.hpp"

namespace traverse::engine {

// Every fix, screened (seed §5): accepted or rejected with the reason; none is dropped.
struct ScreenedFix {
  GnssFix fix;
  bool accepted = false;
  std::string reason;          // "accepted", "accepted (re-acquired)", "accuracy", "duplicate", …
  double innovation_m = kNaN;  // against dead reckoning, when it was there to compare
  bool moved_position = false;  // the real-time position was updated with it
};

// Everything the core is told about the session before its samples arrive.
struct EngineConfig {
  Device device;
  Subject subject;
  StoredCalibration calibration;
  bool gyroscope_bias_removed = false;       // by the phone's OS (session.hpp)
  std::optional<StepModel> step_model;       // the walker's learnt parameters, else seeded
  std::vector<ControlPoint> control_points;  // known points: the first one is the start
  std::optional<double> t0_unix;
  // The Earth's field where the walk is, from the World Magnetic Model (resolved by the caller:
  // the core does no geodesy). The stored calibration's declination overrides this one.
  std::optional<double> declination_deg;
  std::optional<double> field_strength_ut, field_dip_deg;  // reported beside the fitted field
  // The azimuth of the building's walls (true, degrees, any of the four), when the surveyor
  // knows it: straight stretches along them hold the heading (building_grid.hpp).
  std::optional<double> grid_azimuth_deg;
  int grid_learnt_sessions = 0;  // the grid was learnt from this many stored walks (0: given)
  std::optional<double> storey_height_m;  // for floors (altitude.hpp's default otherwise)
  double max_stream_lag_s = 1.0;  // a stream this far behind the others is treated as stalled
  // The caller merges the streams itself and pushes every sample in time order (as
  // reconstruct() does): the core then needs no buffer to wait for the slower streams.
  bool time_ordered_input = false;
  // Seed §2's motion patterns (motion_classifier.hpp); off, every step is forward.
  bool motion_patterns = true;
};

// Where the traverse is tied to the Earth (seed §5: "the two start and end points that need
// known coordinates will be either survey points or GPS fixes").
struct Anchor {
  enum class Kind { none, control_point, gnss } kind = Kind::none;
  double t = kNaN, lat = kNaN, lon = kNaN, alt = kNaN, sigma_m = 0;
  std::string name;
  bool resolved = false;    // e/n below are known (the walk has passed t)
  double e_m = 0, n_m = 0;  // traverse coordinates at t
  double var_e = 0, var_n = 0, cov_en = 0;
};

std::string_view to_string(Anchor::Kind k);

struct EngineSummary {
  int steps = 0;
  double distance_m = 0;
  double t_first = kNaN, t_last = kNaN;  // first step's start, last step's time
  double duration_s = 0;
  int disturbed_steps = 0;
  EnumArray<int, AzimuthSource, kAzimuthSources> steps_by_source;

  Vec3 gyro_bias_rad_s{};
  std::string gyro_bias_source = "none";  // "still period", "stored", "removed by the OS", "none"
  int still_periods = 0;
  double heading_bias_residual_deg_s = 0;  // what the heading filter still removes

  std::string mag_calibration = "none";  // "ellipsoid", "sphere", "horizontal", "stored", "none"
  std::optional<IronCalibration> iron;
  std::optional<HorizontalCalibration> horizontal;
  double mag_coverage = 0;            // solid-angle fraction seen by the 3-D collector
  int mag_calibration_restarts = 0;   // the collector started again: its cells disagreed
  bool shared_compass_error = false;  // the field was bent: the heading models the shared error
  double wmm_field_ut = kNaN, wmm_dip_deg = kNaN;  // the Earth's field there, for comparison
  double declination_deg = 0;
  std::string declination_source = "none";   // "stored", "wmm", "none"
  double misalignment_deg = 0;               // applied to the walking direction
  std::string misalignment_source = "none";  // "stored", "estimated", "none"
  double misalignment_estimate_deg = kNaN;   // from the acceleration pattern, used or not
  double misalignment_axis_ratio = 0;        // its confidence (principal / minor variance)
  StepModel step_model{};
  StepModelSource step_model_source = StepModelSource::seeded;

  bool barometer = false;
  double storey_height_m = 0;
  double start_height_m = kNaN;  // of the start above the ellipsoid, once a known height gave it
  std::vector<ElevatorRide> elevator_rides;
  int steps_during_rides = 0;      // detected by the accelerometer, not counted
  int steps_while_handled = 0;     // the device turned over in the hand: not counted either
  double grid_azimuth_deg = kNaN;  // the building's grid, in [0, 90), when given
  int grid_aligned_steps = 0;      // steps whose azimuth the grid corrected
  int grid_learnt_sessions = 0;    // learnt from this many stored walks (0: given)
  // What this walk says about its building's walls (wall_evidence.hpp), for the walks after it;
  // none when a given grid held it (a learnt one: reconstruct() adds a pass without it).
  std::optional<WallEvidence> walls;

  Anchor anchor;
  int control_points_used = 0;
  // GNSS (seed §5): fixes seen and accepted, and what they taught.
  int fixes = 0, fixes_accepted = 0, position_updates = 0;
  int reanchors = 0;  // dead reckoning found diverged and moved onto a run of agreeing fixes
  bool step_model_adapted = false;
  double gnss_heading_offset_deg = 0, gnss_heading_offset_sigma_deg = kNaN;
  // How that offset drifts (the gyroscope's bias where no compass holds the azimuth), °/s.
  double gnss_heading_drift_deg_s = 0, gnss_heading_drift_sigma_deg_s = kNaN;
  int heading_offset_updates = 0,
      step_model_updates = 0;  // after the start, in real time (post: all, in the adjustment)
  std::vector<ValidationIssue> issues;
  EnumArray<std::size_t, Sensor, kSensors> samples;  // accepted, of each stream
};

class Engine {
 public:
  explicit Engine(EngineConfig config);
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  // Samples in any interleaving of the streams, each stream in its own time order. The core
  // merges them by time: the IMU streams wait for each other (up to max_stream_lag_s), the
  // barometer and GNSS wait for the IMU. The steps decided are reconstruct()'s real-time ones.
  void push_accelerometer(double t, double x, double y, double z);
  void push_gyroscope(double t, double x, double y, double z);
  void push_magnetometer(double t, double x, double y, double z);
  void push_pressure(double t, double hpa);
  void push_gnss(const GnssFix& fix);
  // What becomes known of the place after the start (a live session's first fix; the core does
  // no geodesy): the Earth's field there, from the next magnetometer sample on (a stored
  // declination still wins), and the building's grid, from the next step on.
  void set_earth_field(double declination_deg, double field_strength_ut, double field_dip_deg);
  void set_grid(double azimuth_deg, int learnt_sessions);
  // End of input: processes what is buffered and decides pending steps.
  void finish();

  // Steps decided since the last call, in order; with `records`, the heading filter's state
  // around each of them is appended there too (for post-processing).
  std::vector<Step> take_steps(std::vector<HeadingRecord>* records = nullptr);
  // Fixes screened since the last call, in order.
  std::vector<ScreenedFix> take_fixes();
  EngineSummary summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The session's own configuration (device, subject, calibration, control points).
EngineConfig config_for(const Session& session);

struct Reconstruction {
  std::vector<Step> steps;
  std::vector<ScreenedFix> fixes;
  EngineSummary summary;
};

// realtime: every step as it was decided live, from the past only; post: the same pass, then
// the headings smoothed with the whole walk (heading_smoother.hpp), the traverse adjusted
// between its known points and the whole walk's altitude in one datum (altitude_datum.hpp).
enum class Mode { realtime, post };
// The names the command line, the REST parameters and the stored trajectories use.
constexpr std::string_view to_string(Mode m) {
  return m == Mode::post ? "post" : "realtime";
}
constexpr std::optional<Mode> mode_from_string(std::string_view s) {
  if (s == "post") return Mode::post;
  if (s == "realtime") return Mode::realtime;
  return std::nullopt;
}

// A whole session through the incremental core, samples merged in time order; with
// `records`, the heading filter's state at every step as the real-time pass left it.
Reconstruction reconstruct(const Session& session, const EngineConfig& config,
                           Mode mode = Mode::post, std::vector<HeadingRecord>* records = nullptr);

}  // namespace traverse::engine
