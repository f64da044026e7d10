#include "engine/gnss_screening.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::engine {

std::string_view to_string(FixReason r) {
  switch (r) {
    case FixReason::accepted:
      return "accepted";
    case FixReason::reacquired:
      return "accepted (re-acquired)";
    case FixReason::accuracy:
      return "accuracy";
    case FixReason::duplicate:
      return "duplicate";
    case FixReason::frozen:
      return "frozen";
    case FixReason::speed:
      return "speed";
    case FixReason::jump:
      return "jump";
    case FixReason::innovation:
      return "innovation";
  }
  return "unknown";
}

namespace {

// rᵀ S⁻¹ r for a 2×2 symmetric S = [[a, c], [c, b]].
double mahalanobis2(double re, double rn, double a, double b, double c) {
  const double det = a * b - c * c;
  if (!(det > 0)) return INFINITY;
  return (b * re * re - 2 * c * re * rn + a * rn * rn) / det;
}

double mean_dr_variance(const DrState& dr) {
  return 0.5 * (dr.var_e + dr.var_n);
}

}  // namespace

template <class Skip>
GnssScreener::OffsetSums GnssScreener::offsets_to_dr(const std::vector<Trusted>& fixes,
                                                     double dr_var, Skip skip) {
  OffsetSums o;
  for (const Trusted& p : fixes) {
    if (skip(p)) continue;
    if (p.dr_var > dr_var + 1e-9) o.dr_moved = true;
    o.de += p.e - p.dr_e;
    o.dn += p.n - p.dr_n;
    o.hh += p.h * p.h;
    o.oldest_var = std::min(o.oldest_var, p.dr_var);
    ++o.count;
  }
  return o;
}

// The track of the recent accepted fixes, carried to the new fix's time. With DR the recent
// fixes' mean offset to DR moves with DR (its relative error over 30 s is small, whatever its
// absolute drift); DR's covariance only grows between updates, so one that shrank means the
// caller has moved DR and the stored offsets no longer apply. Without DR: a constant-velocity
// line through the recent fixes. Each fix's error is taken as fully present in the mean
// (successive fixes' errors are strongly correlated), so the gate is not made too tight.
std::optional<bool> GnssScreener::jumps(const LocalFix& f, const DrState& dr) const {
  const double h2 = f.h_acc_m * f.h_acc_m;
  if (dr.valid) {
    const OffsetSums o = offsets_to_dr(track_, mean_dr_variance(dr), [&](const Trusted& p) {
      return f.t - p.t > settings.track_horizon_s || !p.dr_valid;
    });
    const int k = o.count;
    if (k >= 2 && !o.dr_moved) {
      const double re = (f.e_m - dr.e) - o.de / k, rn = (f.n_m - dr.n) - o.dn / k;
      const double v = h2 + o.hh / k + std::max(0.0, mean_dr_variance(dr) - o.oldest_var);
      return (re * re + rn * rn) / v > settings.jump_gate;
    }
  }
  // Least-squares line e = ē + v_e (t − t̄) (and n alike) through the recent fixes.
  int k = 0;
  double st = 0, se = 0, sn = 0, hh = 0;
  for (const Trusted& p : track_) {
    if (f.t - p.t > settings.track_line_window_s) continue;
    st += p.t;
    se += p.e;
    sn += p.n;
    hh += p.h * p.h;
    ++k;
  }
  if (k < 3) return std::nullopt;
  const double tm = st / k, em = se / k, nm = sn / k;
  double stt = 0, ste = 0, stn = 0;
  for (const Trusted& p : track_) {
    if (f.t - p.t > settings.track_line_window_s) continue;
    stt += (p.t - tm) * (p.t - tm);
    ste += (p.t - tm) * (p.e - em);
    stn += (p.t - tm) * (p.n - nm);
  }
  if (stt < 1e-6) return std::nullopt;
  const double dt = f.t - tm;
  const double re = f.e_m - (em + ste / stt * dt), rn = f.n_m - (nm + stn / stt * dt);
  const double v = h2 + hh / k * (1.0 / k + dt * dt / stt);  // ē's and v̂'s variances
  return (re * re + rn * rn) / v > settings.jump_gate;
}

void GnssScreener::accept(const LocalFix& f, const DrState& dr) {
  have_accepted_ = true;
  last_accepted_ = f;
  track_.push_back({f.t, f.e_m, f.n_m, f.h_acc_m, dr.e, dr.n, mean_dr_variance(dr), dr.valid});
  const auto keep = static_cast<std::size_t>(std::max(settings.track_fixes, 1));
  if (track_.size() > keep) track_.erase(track_.begin(), track_.end() - static_cast<long>(keep));
  run_.clear();
}

void GnssScreener::dr_updated(const DrState& after) {
  if (!after.valid || !last_dr_.valid) return;
  const double se = after.e - last_dr_.e, sn = after.n - last_dr_.n;
  // Referenced to the moved DR, the stored fixes' offsets shrink by the move, and DR's
  // growth since them is measured from its new (smaller) variance.
  for (std::vector<Trusted>* list : {&track_, &run_})
    for (Trusted& p : *list) {
      p.dr_e += se;
      p.dr_n += sn;
      p.dr_var = std::min(p.dr_var, mean_dr_variance(after));
    }
  if (offset_valid_) {
    offset_e_ -= se;
    offset_n_ -= sn;
  }
  if (frozen_from_.valid) {
    frozen_from_.e += se;
    frozen_from_.n += sn;
  }
  last_dr_ = after;
}

namespace {

FixVerdict rejected(FixReason why) {
  FixVerdict v;
  v.reason = why;
  return v;
}

FixVerdict accepted(FixReason why) {
  FixVerdict v;
  v.accepted = true;
  v.reason = why;
  return v;
}

}  // namespace

bool GnssScreener::duplicate(const LocalFix& f) const {
  if (!have_screened_) return false;
  const double dt = f.t - last_screened_.t;
  const double d = std::hypot(f.e_m - last_screened_.e_m, f.n_m - last_screened_.n_m);
  return dt <= 0 || (dt <= settings.same_epoch_s && d <= settings.same_position_m);
}

// The run of epochs at one position starts where the position last changed; DR's walk is
// measured from there (a slow walker covers less than a metre between two epochs).
bool GnssScreener::frozen(const LocalFix& f, const DrState& dr) {
  const bool same_position =
      have_screened_ && std::hypot(f.e_m - last_screened_.e_m, f.n_m - last_screened_.n_m) <=
                            settings.frozen_position_m;
  if (!same_position) frozen_from_ = dr;
  const bool dr_walked_on =
      same_position && dr.valid && frozen_from_.valid &&
      std::hypot(dr.e - frozen_from_.e, dr.n - frozen_from_.n) >= settings.frozen_walked_m;
  have_screened_ = true;
  last_screened_ = f;
  last_dr_ = dr;
  return dr_walked_on;
}

// The reported speed, or, with no track to judge the fix by, the speed needed to reach it.
bool GnssScreener::too_fast(const LocalFix& f, const std::optional<bool>& jump) const {
  if (std::isfinite(f.speed_m_s) && f.speed_m_s > settings.max_reported_speed_m_s) return true;
  if (!have_accepted_ || jump) return false;
  const double dt = f.t - last_accepted_.t;
  const double d = std::hypot(f.e_m - last_accepted_.e_m, f.n_m - last_accepted_.n_m);
  const double h = std::hypot(f.h_acc_m, last_accepted_.h_acc_m);
  return d > settings.max_speed_m_s * dt + settings.speed_allowance_sigma * h;
}

FixVerdict GnssScreener::screen(const LocalFix& f, const DrState& dr) {
  if (!std::isfinite(f.t) || !std::isfinite(f.e_m) || !std::isfinite(f.n_m) ||
      !std::isfinite(f.h_acc_m) || f.h_acc_m <= 0 || f.h_acc_m > settings.max_h_acc_m)
    return rejected(FixReason::accuracy);
  // A record not newer than the previous one, or the same position a few ms later.
  if (duplicate(f)) return rejected(FixReason::duplicate);
  if (frozen(f, dr)) return rejected(FixReason::frozen);

  const std::optional<bool> jump = jumps(f, dr);
  if (too_fast(f, jump)) {
    run_.clear();
    return rejected(FixReason::speed);
  }
  if (jump.value_or(false)) {
    run_.clear();
    return rejected(FixReason::jump);
  }
  if (!dr.valid) {
    accept(f, dr);
    return accepted(FixReason::accepted);
  }
  return against_dr(f, dr);
}

// Innovation against DR: S = P_DR + h² I (seed §5: the fix and the traverse, each with its
// own covariance). First against DR itself: if it agrees, any re-acquired offset is over.
FixVerdict GnssScreener::against_dr(const LocalFix& f, const DrState& dr) {
  const double h2 = f.h_acc_m * f.h_acc_m;
  const double re = f.e_m - dr.e, rn = f.n_m - dr.n;
  const double m2 = mahalanobis2(re, rn, dr.var_e + h2, dr.var_n + h2, dr.cov_en);
  FixVerdict v;
  v.innovation_e_m = re;
  v.innovation_n_m = rn;
  v.innovation_m = std::hypot(re, rn);
  v.mahalanobis = m2;
  if (m2 <= settings.innovation_gate) {
    offset_valid_ = false;
    accept(f, dr);
    v.accepted = true;
    v.reason = FixReason::accepted;
    return v;
  }
  if (offset_valid_) {
    // A one-state (isotropic) Kalman filter on the offset: it random-walks as DR drifts on.
    offset_var_ += settings.offset_random_walk_m2_s * std::max(0.0, f.t - offset_t_);
    offset_t_ = f.t;
    const double oe = re - offset_e_, on = rn - offset_n_;
    const double mo =
        mahalanobis2(oe, on, dr.var_e + h2 + offset_var_, dr.var_n + h2 + offset_var_, dr.cov_en);
    if (mo <= settings.innovation_gate) {
      const double k = offset_var_ / (offset_var_ + h2);
      offset_e_ += k * oe;
      offset_n_ += k * on;
      offset_var_ *= 1 - k;
      accept(f, dr);
      v.accepted = true;
      v.reason = FixReason::accepted;
      v.innovation_e_m = oe;
      v.innovation_n_m = on;
      v.innovation_m = std::hypot(oe, on);
      v.mahalanobis = mo;
      return v;
    }
  }
  if (!reacquired(f, dr, re, rn)) {
    v.reason = FixReason::innovation;
    return v;
  }
  v.accepted = true;
  v.reason = FixReason::reacquired;
  return v;
}

// Rejected against DR: does it agree with the run of rejected fixes before it (their offsets to
// DR)? Once the run is long enough, DR has drifted by the run's mean offset: the fixes are
// believed again, and the offset is learnt.
bool GnssScreener::reacquired(const LocalFix& f, const DrState& dr, double re, double rn) {
  const double h2 = f.h_acc_m * f.h_acc_m;
  const Trusted here{f.t, f.e_m, f.n_m, f.h_acc_m, dr.e, dr.n, mean_dr_variance(dr), true};
  if (!run_.empty()) {
    const OffsetSums o = offsets_to_dr(run_, here.dr_var, [](const Trusted&) { return false; });
    const double k = static_cast<double>(run_.size());
    const double ce = re - o.de / k, cn = rn - o.dn / k;
    const double var = h2 + o.hh / k + std::max(0.0, here.dr_var - o.oldest_var);
    if (o.dr_moved || (ce * ce + cn * cn) / var > settings.innovation_gate) run_.clear();
  }
  run_.push_back(here);
  if (static_cast<int>(run_.size()) < std::max(settings.reacquire_fixes, 1)) return false;

  const OffsetSums o = offsets_to_dr(run_, here.dr_var, [](const Trusted&) { return false; });
  const double k = static_cast<double>(run_.size());
  offset_valid_ = true;
  offset_e_ = o.de / k;
  offset_n_ = o.dn / k;
  offset_var_ = o.hh / k / k;
  offset_t_ = f.t;
  std::vector<Trusted> run = std::move(run_);
  accept(f, dr);
  track_.assign(
      run.end() - std::min<long>(static_cast<long>(run.size()), std::max(settings.track_fixes, 1)),
      run.end());
  return true;
}

}  // namespace traverse::engine
