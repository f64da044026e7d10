#include "engine/gnss_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/angle.hpp"
#include "engine/heading_filter.hpp"

namespace traverse::engine {

namespace {

constexpr std::size_t kKnots = 32;       // ≈ 16 s of walking to place a late fix in
constexpr std::size_t kMaxPending = 16;  // fixes waiting for DR; more means standing still

double sq(double x) {
  return x * x;
}

}  // namespace

void GnssAdaptation::initialise(const StepModel& seed) {
  seed_ = seed;
  a_ = seed.a_m;
  b_ = seed.b_m_per_hz;
  p_aa_ = sq(settings.prior_sigma_a_m);
  p_bb_ = sq(settings.prior_sigma_b_m_per_hz);
  p_ab_ = 0;
  observations_ = 0;
  distance_m_ = 0;
  initialised_ = true;
}

void GnssAdaptation::import_step_model(const StepModelEstimate& carried) {
  seed_ = carried.model;
  a_ = carried.model.a_m;
  b_ = carried.model.b_m_per_hz;
  // Another day, other shoes, another load: the carried certainty is widened a little.
  p_aa_ = carried.var_a + sq(settings.between_sessions_sigma_a_m);
  p_bb_ = carried.var_b + sq(settings.between_sessions_sigma_b_m_per_hz);
  p_ab_ = carried.cov_ab;
  observations_ = carried.observations;
  distance_m_ = carried.distance_m;
  initialised_ = true;
}

void GnssAdaptation::heading_unknown() {
  initialise_heading_offset(0.0, std::numbers::pi,
                            settings.prior_sigma_drift_gyro_only_deg_s * kDeg);
}

void GnssAdaptation::initialise_heading_offset(double offset_rad, double sigma_rad,
                                               double drift_sigma_rad_s) {
  heading_ = wrap_pi(offset_rad);
  drift_ = 0;
  p_heading_ = sq(sigma_rad);
  p_heading_drift_ = 0;
  p_drift_ = sq(std::isfinite(drift_sigma_rad_s) ? drift_sigma_rad_s
                                                 : settings.prior_sigma_drift_deg_s * kDeg);
  heading_t_ = t_ref_ = kNaN;
  heading_initialised_ = true;
}

StepModel GnssAdaptation::step_model() const {
  return {a_, b_, seed_.sigma_k};
}

StepModelEstimate GnssAdaptation::export_step_model() const {
  return {step_model(), p_aa_, p_bb_, p_ab_, observations_, distance_m_};
}

double GnssAdaptation::heading_offset_sigma_rad() const {
  return heading_initialised_ ? std::sqrt(p_heading_) : settings.prior_sigma_heading_deg * kDeg;
}

double GnssAdaptation::heading_drift_sigma_rad_s() const {
  return heading_initialised_ ? std::sqrt(p_drift_) : settings.prior_sigma_drift_deg_s * kDeg;
}

double GnssAdaptation::heading_correction_rad(double t) const {
  const double h = std::isfinite(t_ref_) && std::isfinite(t) ? t - t_ref_ : 0.0;
  return heading_ + drift_ * h;
}

double GnssAdaptation::heading_correction_sigma_rad(double t) const {
  if (!heading_initialised_) return heading_offset_sigma_rad();
  const double h = std::isfinite(t_ref_) && std::isfinite(t) ? t - t_ref_ : 0.0;
  return std::sqrt(std::max(p_heading_ + 2 * h * p_heading_drift_ + h * h * p_drift_, 0.0));
}

void GnssAdaptation::on_step(const StepSample& s) {
  if (!initialised_) initialise(seed_step_model(kNaN, kNaN));
  if (!std::isfinite(s.t) || !std::isfinite(s.length_m) || !std::isfinite(s.azimuth_rad) ||
      !(s.frequency_hz > 0) || !std::isfinite(s.frequency_hz) || (!knots_.empty() && s.t < now_.t))
    return;
  const double start =
      knots_.empty() ? s.t - 1.0 / s.frequency_hz : std::max(now_.t, s.t - 1.0 / s.frequency_hz);
  const double ca = std::cos(s.azimuth_rad), sa = std::sin(s.azimuth_rad);
  now_.t = s.t;
  now_.e += s.length_m * sa;
  now_.n += s.length_m * ca;
  now_.path += s.length_m;
  now_.sc += ca;
  now_.ss += sa;
  now_.sfc += s.frequency_hz * ca;
  now_.sfs += s.frequency_hz * sa;
  now_.var_d += sq(step_length(seed_, s.frequency_hz).sigma_m);
  now_.d_t += s.length_m * s.t;
  if (knots_.size() == kKnots) {
    base_ = knots_.front().end;
    knots_.erase(knots_.begin());
  }
  knots_.push_back({start, now_});
  // The fixes DR has now reached.
  std::size_t used = 0;
  while (used < pending_.size() && pending_[used].t <= now_.t) use_fix(pending_[used++]);
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(used));
}

void GnssAdaptation::on_fix(const LocalFix& fix) {
  if (!initialised_) initialise(seed_step_model(kNaN, kNaN));
  if (!std::isfinite(fix.t) || !std::isfinite(fix.e_m) || !std::isfinite(fix.n_m) ||
      !(fix.h_acc_m > 0))
    return;
  if (!knots_.empty() && fix.t <= now_.t) {
    use_fix(fix);
    return;
  }
  pending_.push_back(fix);
  // No step for many fixes: the walker stands, DR stays where it is.
  if (pending_.size() > kMaxPending) {
    use_fix(pending_.front());
    pending_.erase(pending_.begin());
  }
}

// The sums at time t: linear within a step, constant between steps (standing still).
GnssAdaptation::Cumulative GnssAdaptation::dr_at(double t) const {
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    const Knot& k = knots_[i];
    if (t > k.end.t) continue;
    const Cumulative& p = i == 0 ? base_ : knots_[i - 1].end;
    if (t <= k.start_t || k.end.t <= k.start_t) {
      Cumulative at = p;
      at.t = t;
      return at;
    }
    const double w = (t - k.start_t) / (k.end.t - k.start_t);
    auto mix = [w](double x0, double x1) { return x0 + w * (x1 - x0); };
    return {t,
            mix(p.e, k.end.e),
            mix(p.n, k.end.n),
            mix(p.path, k.end.path),
            mix(p.sc, k.end.sc),
            mix(p.ss, k.end.ss),
            mix(p.sfc, k.end.sfc),
            mix(p.sfs, k.end.sfs),
            mix(p.var_d, k.end.var_d),
            mix(p.d_t, k.end.d_t)};
  }
  Cumulative at = now_;
  at.t = t;
  return at;
}

void GnssAdaptation::use_fix(const LocalFix& fix) {
  const Cumulative c = dr_at(fix.t);
  // The endpoint: DR here plus the mean offset of the last few fixes to DR.
  offsets_.push_back({fix.t, fix.e_m - c.e, fix.n_m - c.n, fix.h_acc_m});
  const auto keep = static_cast<std::size_t>(std::max(settings.endpoint_fixes, 1));
  while (offsets_.size() > keep || fix.t - offsets_.front().t > settings.endpoint_window_s)
    offsets_.erase(offsets_.begin());
  double de = 0, dn = 0, hh = 0;
  for (const Offset& o : offsets_) {
    de += o.de;
    dn += o.dn;
    hh += o.h * o.h;
  }
  const double k = static_cast<double>(offsets_.size());
  const double rho = settings.fix_error_correlation;
  const Endpoint here{c, c.e + de / k, c.n + dn / k, hh / k * (rho + (1 - rho) / k)};

  // A baseline starts at a fully averaged endpoint (or one spanning the window, if fixes are
  // sparse): its error enters every observation until the next one.
  if (!have_anchor_) {
    if (!std::isfinite(anchor_wait_t_)) anchor_wait_t_ = fix.t;
    if (offsets_.size() >= keep || fix.t - anchor_wait_t_ >= settings.endpoint_window_s) {
      anchor_ = here;
      have_anchor_ = true;
      anchor_wait_t_ = kNaN;
    }
    return;
  }
  // The baseline grows while the walk stays straight and is used at its longest: when it
  // reaches the target length, or at the first fix after a turn (ending at the fix before).
  const double path = c.path - anchor_.dr.path;
  if (path < settings.min_baseline_m) return;
  const double chord = std::hypot(c.e - anchor_.dr.e, c.n - anchor_.dr.n);
  if (path > settings.max_path_chord_ratio * chord) {
    if (!have_candidate_) ++counts_.turned;
    // After an outlier neither end is trusted: the next fix starts afresh.
    have_anchor_ = !have_candidate_ || observe(anchor_, candidate_);
    anchor_ = here;
    have_candidate_ = false;
    return;
  }
  const double g = std::hypot(here.e - anchor_.e, here.n - anchor_.n);
  const bool good = g >= settings.min_baseline_m &&
                    std::sqrt(here.var + anchor_.var) <= settings.max_sigma_per_baseline * g;
  if (good && g >= settings.target_baseline_m) {
    have_anchor_ = observe(anchor_, here);
    anchor_ = here;
    have_candidate_ = false;
  } else if (good) {
    candidate_ = here;
    have_candidate_ = true;
  } else if (path > settings.max_baseline_m) {
    ++counts_.abandoned;
    anchor_ = here;
    have_candidate_ = false;
  }
}

// A run of heading outliers that agree with each other: the offset diverged (a compass bent for
// minutes, an uncalibrated one off by tens of degrees). It restarts at their mean, as uncertain
// as one of them, with the drift kept.
bool GnssAdaptation::heading_diverged(double nu, double var) {
  heading_run_.push_back({nu, var});
  const auto need = static_cast<std::size_t>(std::max(settings.heading_reset_baselines, 1));
  if (heading_run_.size() > need) heading_run_.erase(heading_run_.begin());
  if (heading_run_.size() < need) return false;
  double w = 0, mean = 0, worst_var = 0;
  for (const HeadingOutlier& h : heading_run_) {
    w += 1 / h.var;
    mean += h.nu / h.var;
    worst_var = std::max(worst_var, h.var);
  }
  mean /= w;
  for (const HeadingOutlier& h : heading_run_)
    if (sq(h.nu - mean) > sq(settings.gate_sigma) * h.var) return false;
  heading_ = wrap_pi(heading_ + mean);
  p_heading_ = worst_var;
  p_heading_drift_ = 0;
  heading_run_.clear();
  ++counts_.heading_resets;
  ++counts_.heading_updates;
  return true;
}

bool GnssAdaptation::observe(const Endpoint& p, const Endpoint& q) {
  const double ge = q.e - p.e, gn = q.n - p.n, g = std::hypot(ge, gn);
  const double de = q.dr.e - p.dr.e, dn = q.dr.n - p.dr.n;
  const double path = q.dr.path - p.dr.path;
  const double var_ends = p.var + q.var;  // per axis, so also along and across the chord
  const double gate2 = sq(settings.gate_sigma);

  // Step length: |G| = a Σ cos(α_i − β) + b Σ f_i cos(α_i − β), β the DR chord's azimuth.
  const double beta = std::atan2(de, dn), cb = std::cos(beta), sb = std::sin(beta);
  const double h_a = cb * (q.dr.sc - p.dr.sc) + sb * (q.dr.ss - p.dr.ss);
  const double h_b = cb * (q.dr.sfc - p.dr.sfc) + sb * (q.dr.sfs - p.dr.sfs);
  p_aa_ += sq(settings.walk_sigma_a_m_sqrt_km) * path / 1000.0;
  p_bb_ += sq(settings.walk_sigma_b_m_per_hz_sqrt_km) * path / 1000.0;
  const double r_len =
      var_ends + (q.dr.var_d - p.dr.var_d) + sq(settings.length_model_fraction * path);
  const double ph_a = p_aa_ * h_a + p_ab_ * h_b, ph_b = p_ab_ * h_a + p_bb_ * h_b;  // P Hᵀ
  const double s_len = h_a * ph_a + h_b * ph_b + r_len;
  const double nu_len = g - (a_ * h_a + b_ * h_b);

  // Heading: the GNSS chord's azimuth minus DR's, σ = across-chord error / baseline, seen at the
  // baseline's mean time (row (1, t̄ − t₀)).
  if (!heading_initialised_)
    initialise_heading_offset(0.0, settings.prior_sigma_heading_deg * kDeg);
  if (std::isfinite(heading_t_)) {
    const double dt = std::max(0.0, q.dr.t - heading_t_);
    p_heading_ += sq(settings.heading_walk_deg_sqrt_s * kDeg) * dt;
    if (p_drift_ > 0) p_drift_ += sq(settings.drift_walk_deg_s_sqrt_s * kDeg) * dt;  // modelled
  }
  heading_t_ = q.dr.t;
  const double t_mean = path > 0 ? (q.dr.d_t - p.dr.d_t) / path : q.dr.t;
  if (!std::isfinite(t_ref_)) t_ref_ = t_mean;
  const double h_t = t_mean - t_ref_;
  const double z = wrap_pi(std::atan2(ge, gn) - beta);
  const double r_head = var_ends / (g * g) + sq(settings.heading_model_sigma_deg * kDeg);
  const double ph_o = p_heading_ + p_heading_drift_ * h_t;  // P Hᵀ
  const double ph_w = p_heading_drift_ + p_drift_ * h_t;
  const double s_head = ph_o + h_t * ph_w + r_head;
  const double nu_head = wrap_pi(z - heading_ - drift_ * h_t);

  // One pair, one verdict: an end displaced by multipath shows in either component.
  const bool length_out = nu_len * nu_len > gate2 * s_len;
  const bool heading_out = nu_head * nu_head > gate2 * s_head;
  counts_.length_outliers += length_out;
  counts_.heading_outliers += heading_out;
  if (heading_out && heading_diverged(nu_head, r_head)) return true;
  if (!heading_out) heading_run_.clear();
  if (length_out || heading_out) return false;

  const double k_a = ph_a / s_len, k_b = ph_b / s_len;
  a_ += k_a * nu_len;
  b_ += k_b * nu_len;
  // P − K S Kᵀ (= P − K H P), kept symmetric.
  p_aa_ -= k_a * ph_a;
  p_ab_ -= k_a * ph_b;
  p_bb_ -= k_b * ph_b;
  ++observations_;
  distance_m_ += g;
  ++counts_.length_updates;

  // P − K S Kᵀ with K = P Hᵀ / S.
  heading_ = wrap_pi(heading_ + ph_o / s_head * nu_head);
  drift_ += ph_w / s_head * nu_head;
  p_heading_ -= ph_o * ph_o / s_head;
  p_heading_drift_ -= ph_o * ph_w / s_head;
  p_drift_ -= ph_w * ph_w / s_head;
  ++counts_.heading_updates;
  return true;
}

}  // namespace traverse::engine
