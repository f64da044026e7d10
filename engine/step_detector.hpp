#pragma once
// Step detection over 3-D acceleration: the "occurrence" the seed's §2 counts instead of
// integrating acceleration twice.
//
// Placement-agnostic: it works on the magnitude of the specific force, which does not depend on
// how the device is held. The input (unevenly sampled) is resampled to a fixed grid, low-passed
// (2nd-order Butterworth), and split into alternating peaks and valleys with an adaptive
// hysteresis. A peak is a step candidate; candidates become steps only inside a walking rhythm:
// `confirm_steps` consecutive candidates with plausible and consistent intervals confirm a walk,
// and then all of them are emitted (each event carries its own time, so the late decision loses
// nothing). While walking, a candidate is held `min_interval_s` (a second peak of the same foot
// strike inside that window replaces a weaker one), so a step is decided ≈ 0.3–0.45 s after its
// peak. Settings were chosen on the six Oxford placements together (tests/bench/accuracy_oxford).
// Memory is bounded: the state is a handful of numbers and a fixed-capacity queue; the caller
// drains the decided steps with take_steps().
#include <array>
#include <cstddef>
#include <vector>

namespace traverse::engine {

struct StepDetectorSettings {
  double rate_hz = 100.0;            // internal resampling grid
  double lowpass_hz = 2.5;           // the step fundamental (1–2.5 Hz) passes, jolts do not
  double min_amplitude_mps2 = 1.2;   // peak-to-valley floor: sway, shuffling, handling stay below
  double amplitude_ratio = 0.35;     // a step reaches at least this share of recent steps
  double weak_step_share = 0.5;      // of that bar, for a candidate exactly in a walk's rhythm
  double amplitude_tau_steps = 8.0;  // memory of the recent step amplitude, in steps
  double amplitude_memory_s = 5.0;   // after a walk, that memory fades with this time constant
  double min_interval_s = 0.28;      // fastest step: ≈ 3.6 Hz (running)
  double max_interval_s = 1.6;       // slowest step; a longer pause ends the walk
  double interval_tolerance = 0.3;   // |Δinterval| / mean interval allowed between neighbours
  int confirm_steps = 3;             // candidates in rhythm before a walk is confirmed (≥ 2)
  double max_gap_s = 0.5;            // an input gap longer than this ends the walk
};

struct StepEvent {
  double t = 0;             // the step's time: the acceleration peak of the foot strike, s
  double t_start = 0;       // previous step's t, or t − 1/f for the first step of a walk
  double frequency_hz = 0;  // 1 / (t − t_start)
  double peak_mps2 = 0;     // peak-to-valley amplitude of the filtered magnitude
};

class StepDetector {
 public:
  explicit StepDetector(StepDetectorSettings s = {});

  // Accelerometer specific force in the device frame (m/s², gravity included), t in s, strictly
  // increasing (the caller guarantees it).
  void update(double t, double ax, double ay, double az);
  // Steps decided since the last call, in time order.
  std::vector<StepEvent> take_steps();
  // End of input: decide what is pending (the last step of a confirmed walk).
  void finish();
  // True between the confirmation of a walk and its end (pause, gap, or finish()).
  bool walking() const { return walking_; }

  const StepDetectorSettings& settings() const { return settings_; }

 private:
  struct Peak {
    double t = 0, amplitude = 0;
  };
  // Direct-form II transposed biquad; coefficients from the bilinear transform.
  struct LowPass {
    double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0, z1 = 0, z2 = 0;
    void design(double cutoff_hz, double rate_hz);
    void reset(double x);  // steady state for a constant input x
    double update(double x);
  };
  static constexpr std::size_t kMaxPending = 8;

  void restart(double t, double magnitude);
  void sample(double t, double value);  // one filtered sample on the grid
  void on_candidate(Peak p);
  void emit(const Peak& p, double t_start);
  void end_walk();
  double threshold(double now) const;  // amplitude a candidate needs
  // While walking: t is where the next step is due (the last interval, within the tolerance).
  // A turn's steps are weak (IPIN 2023: 0.9 m/s² against 2 on the straight), and sway that
  // happens to be that regular is rare, so such a candidate needs only weak_step_share of the bar.
  bool in_rhythm(double t) const;

  StepDetectorSettings settings_;
  double dt_ = 0;
  double delay_s_ = 0;  // group delay of the low-pass near DC, removed from peak times
  LowPass lowpass_;

  bool started_ = false;
  double last_t_ = 0, last_magnitude_ = 0;
  double next_grid_t_ = 0;

  // Peak/valley tracker.
  bool seeking_peak_ = true;
  double extreme_ = 0, extreme_t_ = 0;
  double last_valley_ = 0;
  bool have_valley_ = false;

  // Rhythm.
  bool walking_ = false;
  double recent_amplitude_ = 0;
  std::array<Peak, kMaxPending> pending_{};
  std::size_t n_pending_ = 0;
  bool have_held_ = false;  // walking: the newest candidate, waiting to be decided
  Peak held_{};
  double last_step_t_ = 0, last_interval_ = 0;

  std::vector<StepEvent> decided_;
};

}  // namespace traverse::engine
