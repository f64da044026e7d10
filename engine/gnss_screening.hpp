#pragma once
// GNSS fix screening (seed §5: "special care should however be taken concerning multipath and
// thus, solutions require reliable testing before being used for update"). Every fix gets a
// verdict and a reason; rejected fixes are reported, never dropped (the caller stores them).
// The tests, in order, each only when it can be made:
//   accuracy    the reported horizontal accuracy is missing, non-positive or too large;
//   duplicate   the same epoch again (GetSensorData logs every fix twice, a few ms apart);
//   frozen      a later epoch at the very same position while dead reckoning walked on: the
//               receiver repeats its last solution (indoors, for a minute at a time);
//   speed       the reported speed, or (when there is no track) reaching it from the last
//               accepted fix, needs more than a walker's speed;
//   jump        it leaves the track of the recent accepted fixes (multipath); where there is a
//               track this replaces the implied-speed test, judging the same fix more precisely;
//   innovation  Mahalanobis distance to dead reckoning (DR) above a χ²(2) gate.
// When DR has drifted, fixes keep failing the innovation test while agreeing with each other;
// after `reacquire_fixes` such fixes in a row the screener believes them again ("re-acquired")
// and from then on tests fixes against DR plus the offset it has learnt, until DR agrees again
// by itself (e.g. after the caller moved DR onto the fixes).
//
// Coordinates are a local east/north plane in metres. h_acc is taken as the σ of each axis,
// which for Android's 68 % radius is conservative by about 1.5×.
#include <cmath>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/session.hpp"

namespace traverse::engine {

struct LocalFix {
  double t = kNaN;  // s, the caller's clock (the same as the steps')
  double e_m = kNaN, n_m = kNaN;
  double h_acc_m = kNaN;    // reported horizontal accuracy
  double speed_m_s = kNaN;  // reported (Doppler) speed, NaN when absent
};

// The dead-reckoning position at the fix's time and its 2×2 covariance; valid = false before
// the walk is placed (then only the tests that need no DR are made).
struct DrState {
  double e = 0, n = 0;
  double var_e = 0, var_n = 0, cov_en = 0;
  bool valid = false;
};

enum class FixReason { accepted, reacquired, accuracy, duplicate, frozen, speed, jump, innovation };
// "accepted", "accepted (re-acquired)", "accuracy", "duplicate", "frozen", "speed", "jump",
// "innovation".
std::string_view to_string(FixReason r);

struct FixVerdict {
  bool accepted = false;
  FixReason reason = FixReason::accuracy;
  // Against the DR the screener trusts (DR plus the re-acquired offset); NaN when not tested.
  double innovation_e_m = kNaN, innovation_n_m = kNaN;
  double innovation_m = kNaN;
  double mahalanobis = kNaN;  // squared, χ²(2)
};

struct GnssScreenerSettings {
  // Android reports 3–10 m in the open; 15 m keeps a street fix and rejects the network
  // provider's (20–40 m) and the receiver's first, poor solutions (up to 748 m in the IPIN logs).
  double max_h_acc_m = 15.0;
  // A later record of the same epoch: duplicates come 1–80 ms apart, epochs 1 s apart.
  double same_epoch_s = 0.5;
  double same_position_m = 0.01;
  // Frozen: within the log's resolution (1e-6° is 0.11 m) of the last epoch, while DR moved
  // at least this far since the position last changed (standing still, it stays put too).
  double frozen_position_m = 0.15;
  double frozen_walked_m = 1.0;
  // A brisk walk is 2 m/s, a run for the bus 3 m/s; the two fixes' errors are allowed on top.
  double max_speed_m_s = 3.0;
  double speed_allowance_sigma = 2.0;  // × √(h₁² + h₂²)
  double max_reported_speed_m_s = 4.5;
  // The recent accepted fixes form the track a new fix must continue: up to `track_fixes`
  // within `track_horizon_s`. With DR the track is their mean offset to DR carried forward
  // (valid as long as DR's relative drift is small: 30 s); without DR a straight line at
  // constant velocity through at least 3 of them within 10 s.
  int track_fixes = 5;
  double track_horizon_s = 30.0;
  double track_line_window_s = 10.0;
  double jump_gate = 9.21;        // χ²(2), 99 %
  double innovation_gate = 9.21;  // χ²(2), 99 %
  // Re-acquisition: this many innovation rejections in a row that agree with each other
  // (their offsets to DR within the χ²(2) gate of their mean).
  int reacquire_fixes = 5;
  // How fast the re-acquired offset may wander (DR keeps drifting): m²/s added to its variance.
  double offset_random_walk_m2_s = 0.05;
};

struct GnssScreener {
  GnssScreenerSettings settings;

  FixVerdict screen(const LocalFix& fix, const DrState& dr);
  // The caller has just moved DR (a position update with the fix just screened, a control
  // point): `after` is DR at that fix's time once moved. The stored references to DR follow it.
  void dr_updated(const DrState& after);

  // The offset (fix − DR) learnt at re-acquisition, while it is in use.
  bool has_dr_offset() const { return offset_valid_; }
  double dr_offset_e() const { return offset_e_; }
  double dr_offset_n() const { return offset_n_; }

 private:
  struct Trusted {  // an accepted fix and the DR at its time
    double t, e, n, h;
    double dr_e, dr_n, dr_var;  // dr_var: mean of DR's two variances
    bool dr_valid;
  };
  // The fixes' offsets to DR summed, with the smallest DR variance among them; dr_moved when
  // DR's variance (now dr_var) is below one of theirs: DR has been moved since.
  struct OffsetSums {
    int count = 0;
    double de = 0, dn = 0, hh = 0, oldest_var = INFINITY;
    bool dr_moved = false;
  };
  template <class Skip>
  static OffsetSums offsets_to_dr(const std::vector<Trusted>& fixes, double dr_var, Skip skip);

  // The tests, in order (see the top of this file).
  bool duplicate(const LocalFix& f) const;
  bool frozen(const LocalFix& f, const DrState& dr);  // remembers f as the last screened
  std::optional<bool> jumps(const LocalFix& f, const DrState& dr) const;  // none: no track
  bool too_fast(const LocalFix& f, const std::optional<bool>& jump) const;
  FixVerdict against_dr(const LocalFix& f, const DrState& dr);
  bool reacquired(const LocalFix& f, const DrState& dr, double re, double rn);
  void accept(const LocalFix& f, const DrState& dr);

  DrState last_dr_{};           // the DR given with the last screened fix
  DrState frozen_from_{};       // the DR where the fixes' position last changed
  bool have_screened_ = false;  // the last fix that passed the accuracy test (duplicates)
  LocalFix last_screened_{};
  bool have_accepted_ = false;
  LocalFix last_accepted_{};
  std::vector<Trusted> track_;  // newest last, at most settings.track_fixes
  std::vector<Trusted> run_;    // consecutive innovation rejections that agree
  bool offset_valid_ = false;
  double offset_e_ = 0, offset_n_ = 0, offset_var_ = 0, offset_t_ = 0;
};

}  // namespace traverse::engine
