#pragma once
// The incremental core's inside (engine.hpp is its outside). The state comes first, grouped by
// concern; the work is spread over files along the seams of the data flow:
//   engine_stream.cpp   the time-ordered merge of the streams (push_*, drain, process)
//   engine.cpp          the per-sample estimators and the step (on_accel, on_gyro, on_step)
//   engine_compass.cpp  the compass pipeline: calibration fits, Eq. 1–4, the history it fills
//   engine_heading.cpp  the heading decision at a step: compass, gyroscope, filter, grid
//   engine_anchor.cpp   the anchor, the control points passed and the GNSS fixes
//   engine_summary.cpp  what the walk's summary reports
// Included by those files only.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/altitude.hpp"
#include "engine/attitude.hpp"
#include "engine/body_frame.hpp"
#include "engine/building_grid.hpp"
#include "engine/compass.hpp"
#include "engine/disturbance.hpp"
#include "engine/engine.hpp"
#include "engine/fifo.hpp"
#include "engine/gnss_adaptation.hpp"
#include "engine/gnss_correlation.hpp"
#include "engine/gnss_screening.hpp"
#include "engine/gyro_bias.hpp"
#include "engine/handling.hpp"
#include "engine/heading_filter.hpp"
#include "engine/misalignment.hpp"
#include "engine/motion_classifier.hpp"
#include "engine/motion_gate.hpp"
#include "engine/sensor.hpp"
#include "engine/step_detector.hpp"
#include "engine/traverse.hpp"

namespace traverse::engine {

struct Sample {
  double t;
  Vec3 v;
};

struct PressureSample {
  double t, hpa;
};

// One entry of the short history the step decisions look back into (bounded in time).
struct HistoryEntry {
  double t = 0;
  double psi_gyro = 0;   // integrated gyro azimuth, rad, unwrapped
  bool compass = false;  // the fields below are valid
  double rc = 0,
         rs = 0;  // compass − gyro azimuth as a unit vector (true azimuth of the forward axis)
  double sigma_compass = 0;
  double magnitude_ut = 0;  // of the calibrated field
  double dip_deg = 0;
};

// What the sensors saw over an interval of the recent history.
struct Window {
  double psi_g = 0;  // mean gyro azimuth
  double z = 0;      // compass − gyro, circular mean
  double sigma_z = 0;
  int compass_samples = 0;
  StepMagnetics mag;
};

// A step's azimuth as the compass and the gyroscope decided it (seed §4), before the
// misalignment, the GNSS's offset and the motion pattern turn it.
struct HeadingDecision {
  double azimuth_rad = 0, sigma_rad = 0;
  AzimuthSource source = AzimuthSource::held;
  bool disturbed = false;
};

template <class T>
using PerImuSensor = EnumArray<T, Sensor, kImuSensors>;

struct Engine::Impl {
  // ---- state ------------------------------------------------------------------------------

  EngineConfig config;

  // The time-ordered merge of the streams, in reconstruct()'s order at equal times:
  // accelerometer, gyroscope, magnetometer, then barometer and GNSS. The IMU streams wait for
  // each other; the barometer and GNSS wait for the IMU streams (up to max_stream_lag_s), so
  // that a fix meets the traverse as it stood at the fix's time, not ahead of queued samples.
  struct Merge {
    EnumArray<StreamValidator, Sensor, kSensors> validators = {{{
        {"accelerometer", limits_for("accelerometer")},
        {"gyroscope", limits_for("gyroscope")},
        {"magnetometer", limits_for("magnetometer")},
        {"barometer", limits_for("barometer")},
    }}};
    PerImuSensor<Fifo<Sample>> queue;
    Fifo<PressureSample> pressure_queue;
    Fifo<GnssFix> gnss_queue;
    PerImuSensor<double> last_pushed = {{-1e300, -1e300, -1e300}};
    double newest_any = -1e300;  // the latest time pushed on any stream
    bool started = false;
    PerImuSensor<bool> seen{};  // a sample of the stream has been processed
    PerImuSensor<std::size_t> late{};
    std::size_t late_samples = 0;
    double processed_t = -1e300;
    bool finished = false;
  } merge;
  // Warnings found while running: samples too late to use, control points not reached.
  std::vector<ValidationIssue> late_issues;

  // The estimators, each with its own update functions.
  StillDetector still;
  GyroBias gyro_bias;
  GravityEstimate gravity;
  StepDetector steps;
  HandlingDetector handling;
  HeadingFilter heading;
  AltitudeFilter altitude;
  BuildingGrid grid;
  StraightWalk straight_walk;
  DisturbanceDetector disturbance;
  MisalignmentEstimator misalignment;
  MotionClassifier motion;
  MotionGate motion_gate;
  Traverse traverse;
  StepModel step_model;
  std::optional<BodyFrame> body;

  // ψ_g, the gyroscope's azimuth (integrated about the vertical), and the rotation about the
  // horizontal axes that leaks into it.
  struct GyroAzimuth {
    double psi = 0, t = kNaN;
    double cos_psi = 1, sin_psi = 0;  // kept by small rotations
    unsigned turns = 0;
    double alignment = kNaN;           // the heading filter's offset when it started (Figure 4)
    double tilt_total_rad = 0;         // rotation about horizontal axes since the start
    double tilt_predicted_rad = 0;     // … at the heading filter's last prediction
    double vertical_rotation_rad = 0;  // since the last prediction
    double tilt_rate_rad_s = 0;        // rotation about horizontal axes, smoothed over ½ s
    void turn(double d);
  } gyro_azimuth;
  double t_accel = kNaN;

  // The compass: its calibration (fitted in the session or stored), the declination and the
  // σ of Eq. 4; `history` keeps what it and the gyroscope said for the step decisions.
  struct Compass {
    MagCalibrationCollector iron_collector;
    HorizontalCalibrationCollector horizontal_collector;
    std::optional<IronCalibration> iron;
    std::optional<HorizontalCalibration> horizontal;
    bool stored = false;
    double next_fit_t = 0;
    double fitted_coverage = 0;
    int failed_fits = 0;  // in a row, before any fit
    std::uint64_t samples = 0;
    double declination_rad = 0;
    double cos_offset = 1, sin_offset = 0;  // of the declination
    double sigma = 0;
    int rate_only_run = 0;  // steps whose compass only the rate test refused
  } compass;
  Fifo<HistoryEntry> history;

  // The walking direction against the device's forward axis, and the walking frame (forward,
  // left, up in device coordinates) for the motion classifier: renewed every eighth
  // accelerometer sample (< 0.1 s), it turns slowly.
  double misalignment_rad = 0;
  // Belt units and phones held in front point their declared axis along the walk to within a
  // few degrees, so the estimate is used only when it is confident; pockets and bags, always.
  bool estimate_misalignment_freely = false;
  struct WalkingFrame {
    double misalignment_rad = 0, cos_misalignment = 1, sin_misalignment = 0;
    Vec3 forward{}, left{}, up{};
    bool valid = false;
    unsigned age = 0;
  } frame;

  // The steps decided, and what the heading filter said at each (for post-processing).
  std::vector<Step> out;
  std::vector<HeadingRecord> records;  // aligned with out
  int step_index = 0;
  double last_step_t = kNaN;
  double last_ground_m = 0;  // the previous step's ground covered
  double last_good_azimuth = kNaN, last_good_sigma = kNaN;
  bool rec_predicted = false;  // the heading filter predicted for the step being decided

  // Where the traverse is tied to the Earth, and the known points it passes after the start.
  Anchor anchor;
  std::vector<const ControlPoint*> later_points;
  std::size_t next_point = 0;

  // GNSS: the screening of every fix, what the fixes teach and their error's correlation.
  struct Gnss {
    GnssScreener screener;
    GnssAdaptation adaptation;
    std::vector<ScreenedFix> out;
    int trusted_run = 0;  // consecutive fixes that could start the traverse
    GnssFix last;
    // A minute of 1 Hz fixes: the receiver as it is now (indoors and out differ within a walk).
    FixCorrelation correlation{60, {}};
    LocalFix last_residual{};  // t, residual east/north, σ per axis
    double diverged_since_t = kNaN, agreed_since_t = kNaN;
    double last_position_fix_t = kNaN;
  } gnss;

  EngineSummary sum;

  // ---- work -------------------------------------------------------------------------------

  explicit Impl(EngineConfig c);

  // engine_stream.cpp
  void push_vec3(Sensor s, double t, Vec3 v);
  void note_late(Sensor s, double t);
  void push_pressure(double t, double hpa);
  void push_gnss(const GnssFix& f);
  void drain(bool all);
  void process(Sensor s, const Sample& smp);
  void finish_all();

  // engine.cpp
  void on_accel(double t, Vec3 f);
  void on_gyro(double t, Vec3 w);
  bool ensure_body();
  void walking_frame_sample(double t, Vec3 f);
  void on_step(const StepEvent& ev);
  bool walked(const StepEvent& ev);
  void adopt_misalignment_estimate();
  double adopt_gnss_learning(double t);  // the heading correction to apply, rad
  MotionType classify_motion(const StepEvent& ev, const StepAltitude& alt);
  void save_heading(HeadingRecord& rec, double psi_g, double gnss_offset, double motion_offset);
  void count_step(const StepEvent& ev, const HeadingDecision& h);
  void set_earth_field(double declination_deg, double strength_ut, double dip_deg);
  void set_grid(double azimuth_deg, int learnt_sessions);

  // engine_compass.cpp
  void on_mag(double t, Vec3 raw);
  void maybe_fit(double t);
  void judge_field(double field_ut);
  void remember(const HistoryEntry& e);
  Window window(double t0, double t1) const;
  double psi_at(double t) const;
  bool compass_usable(const Window& w);

  // engine_heading.cpp
  HeadingDecision decide_heading(const Window& w, double dt, HeadingRecord& rec);
  bool align_to_grid(double psi_g);
  void record_prediction(HeadingRecord& rec, double dt);
  void predict_heading(double dt);

  // engine_anchor.cpp
  void resolve_anchor_before(double t_next_step);
  void pass_control_points_before(double t_next_step);
  void on_gnss(const GnssFix& f);
  bool reanchor_on_fixes(double t);
  void learn_fix_correlation(const LocalFix& f, const DrState& dr, const FixVerdict& v);
  double fix_correlation_time() const;
  double correlated_sigma(const GnssFix& f);
  DrState dr_state() const;
  void find_gnss_anchor(const GnssFix& f);

  // engine_summary.cpp
  EngineSummary summary() const;
};

}  // namespace traverse::engine
