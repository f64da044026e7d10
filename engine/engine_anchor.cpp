// Tying the traverse to the Earth (seed §5): the anchor at the start, the control points passed
// after it, and every GNSS fix screened against dead reckoning, weighed as a correlated error
// and used to re-anchor a walk that diverged.
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/engine_impl.hpp"
#include "engine/local_plane.hpp"

namespace traverse::engine {

namespace {

// Android's fused fixes: an error made now is still there a few seconds later.
constexpr double kFixCorrelationS = 3.0;
constexpr std::size_t kMinCorrelationPairs = 10;  // as the smoother's (gnss_smoother)
// A fix that can start the traverse: reported within this accuracy, and three in a row each
// within the two accuracies plus a brisk walk (3 m/s) of the one before.
constexpr double kAnchorFixAccuracyM = 10.0;
constexpr double kAnchorFixSpeedMS = 3.0;
constexpr double kAnchorFixGapS = 3.0;
constexpr int kAnchorFixRun = 3;

}  // namespace

// The traverse coordinates at the anchor's time are those after the last step before it.
void Engine::Impl::resolve_anchor_before(double t_next_step) {
  if (anchor.kind == Anchor::Kind::none || anchor.resolved) return;
  if (t_next_step <= anchor.t) return;
  anchor.resolved = true;
  traverse.store(anchor);
  traverse.tie_to_anchor();
  if (std::isfinite(anchor.alt) && anchor.kind == Anchor::Kind::control_point)
    altitude.set_reference(anchor.t, anchor.alt);
}

// A control point passed after the start: the summit there is measured (within its σ and the
// anchor's). One the walk cannot have reached (beyond ten standard deviations) is reported and
// not used.
void Engine::Impl::pass_control_points_before(double t_next_step) {
  while (next_point < later_points.size() && later_points[next_point]->t < t_next_step) {
    const ControlPoint& cp = *later_points[next_point++];
    if (!anchor.resolved) continue;
    const LocalPlane plane(anchor.lat, anchor.lon);
    const double ze = anchor.e_m + plane.east(cp.lon), zn = anchor.n_m + plane.north(cp.lat);
    const double sigma = std::hypot(cp.sigma_m, anchor.sigma_m);
    const double var =
        traverse.relative_var_e() + traverse.relative_var_n() + 2 * sigma * sigma + 1.0;
    const double miss = std::hypot(ze - traverse.e, zn - traverse.n);
    if (miss > 10.0 * std::sqrt(var)) {
      late_issues.push_back(
          {Severity::warning, "control_points",
           static_cast<std::size_t>(&cp - config.control_points.data()), "position", miss,
           "inconsistent",
           "control point " +
               (cp.name.empty() ? std::string("at t = ") + std::to_string(cp.t) : cp.name) +
               " is " + std::to_string(std::lround(miss)) +
               " m from where the walk was at its time, beyond ten standard deviations; not "
               "used",
           1});
      continue;
    }
    traverse.update_position(ze, zn, sigma);
    ++sum.control_points_used;
    // The first known height, when the start gave none, makes the altitude absolute.
    if (std::isfinite(cp.alt) && !altitude.referenced()) altitude.set_reference(cp.t, cp.alt);
  }
}

// Without a control point the first trustworthy fix starts the traverse (find_gnss_anchor).
// Every fix is screened against dead reckoning (once the walk is tied to the Earth); an
// accepted one updates the position within what both covariances support and teaches the
// walker's step model and the heading offset.
void Engine::Impl::on_gnss(const GnssFix& f) {
  find_gnss_anchor(f);
  ScreenedFix screened;
  screened.fix = f;
  ++sum.fixes;
  if (!std::isfinite(f.lat) || !std::isfinite(f.lon) || std::abs(f.lat) > 90 ||
      std::abs(f.lon) > 180) {
    screened.reason = "position";
    gnss.out.push_back(screened);
    return;
  }
  if (anchor.kind == Anchor::Kind::none) {
    screened.reason = "no start yet";  // nothing to compare with or to correct
    gnss.out.push_back(screened);
    return;
  }
  const LocalPlane plane(anchor.lat, anchor.lon);
  const LocalFix local{f.t, plane.east(f.lon), plane.north(f.lat), f.h_acc_m, f.speed_m_s};
  const DrState dr = dr_state();
  const FixVerdict v = gnss.screener.screen(local, dr);
  learn_fix_correlation(local, dr, v);
  screened.accepted = v.accepted;
  screened.reason = std::string(to_string(v.reason));
  screened.innovation_m = v.innovation_m;
  if (v.accepted) {
    ++sum.fixes_accepted;
    gnss.adaptation.on_fix(local);
    if (anchor.resolved && !(anchor.kind == Anchor::Kind::gnss && f.t <= anchor.t)) {
      // Re-anchored, the run's agreement stands for this fix: its own accuracy.
      const double sigma = correlated_sigma(f);
      const bool reanchored = reanchor_on_fixes(f.t);
      const auto shift = traverse.update_position(anchor.e_m + local.e_m, anchor.n_m + local.n_m,
                                                  reanchored ? f.h_acc_m : sigma);
      screened.moved_position = shift.e_m != 0 || shift.n_m != 0;
      sum.position_updates += screened.moved_position;
      gnss.screener.dr_updated(dr_state());
    }
  }
  gnss.out.push_back(screened);
}

// Re-acquired: a run of fixes rejected against DR agreed with each other, so DR is what
// diverged (seed §5's fixes are the traverse's known points; DR's own covariance, grown from
// the steps' σ, did not see the divergence coming). DR is as uncertain as the run shows it
// off (its mean offset, isotropic), and the fix about to be used moves it onto the run.
// False without a learnt offset (nothing to re-anchor on).
// Agreement among fixes is evidence only once their errors have had time to part: a run that
// has lasted the receiver's error correlation time (gnss_correlation.hpp; outdoors tens of
// seconds, indoors minutes to hours, where a receiver repeats one biased solution).
bool Engine::Impl::reanchor_on_fixes(double t) {
  const GnssScreener& sc = gnss.screener;
  if (!sc.has_dr_offset() || !std::isfinite(gnss.diverged_since_t)) return false;
  if (!(t - gnss.diverged_since_t >= fix_correlation_time())) return false;
  gnss.diverged_since_t = kNaN;
  const double off2 = sc.dr_offset_e() * sc.dr_offset_e() + sc.dr_offset_n() * sc.dr_offset_n();
  traverse.var_e += off2;
  traverse.var_n += off2;
  ++sum.reanchors;
  return true;
}

// The receiver's error correlation from the recent consecutive fixes' residuals to DR, and
// when the current run of fixes against DR began (its first innovation rejection).
void Engine::Impl::learn_fix_correlation(const LocalFix& f, const DrState& dr,
                                         const FixVerdict& v) {
  const bool epoch = v.accepted || v.reason == FixReason::innovation;
  if (epoch && dr.valid) {
    const double re = f.e_m - dr.e, rn = f.n_m - dr.n, sigma = f.h_acc_m / 1.515;  // 68 %
    const LocalFix& last = gnss.last_residual;
    if (std::isfinite(last.t))
      gnss.correlation.add(f.t - last.t, re - last.e_m, rn - last.n_m, last.h_acc_m, sigma);
    gnss.last_residual = {f.t, re, rn, sigma};
  }
  // A divergence lasts from its first innovation rejection until DR has agreed with the fixes
  // by itself for a correlation time (re-acquired runs come back while the heading is off).
  if (v.reason == FixReason::innovation || v.reason == FixReason::reacquired) {
    if (!std::isfinite(gnss.diverged_since_t)) gnss.diverged_since_t = f.t;
    gnss.agreed_since_t = kNaN;
  } else if (v.accepted && !gnss.screener.has_dr_offset() && std::isfinite(gnss.diverged_since_t)) {
    if (!std::isfinite(gnss.agreed_since_t)) gnss.agreed_since_t = f.t;
    if (f.t - gnss.agreed_since_t >= fix_correlation_time()) gnss.diverged_since_t = kNaN;
  }
}

double Engine::Impl::fix_correlation_time() const {
  return gnss.correlation.pairs() >= kMinCorrelationPairs ? gnss.correlation.tau_s()
                                                          : kFixCorrelationS;
}

// A receiver's fixes are its own filter's output: an error made now is still there a second
// later. Taken as independent, a minute of 1 Hz fixes indoors (each "12 m") would count as
// one fix of 1.5 m and drag the walk onto the receiver's wrong position. Modelled as a
// first-order Gauss–Markov error of correlation time τ, a fix Δt after the last one adds
// only what is new: its σ grows by √((1 + ρ) / (1 − ρ)), ρ = exp(−Δt / τ) (3.2× at 1 Hz).
double Engine::Impl::correlated_sigma(const GnssFix& f) {
  double sigma = f.h_acc_m;
  if (std::isfinite(gnss.last_position_fix_t)) {
    const double rho = std::exp(-std::max(f.t - gnss.last_position_fix_t, 1e-3) / kFixCorrelationS);
    sigma *= std::sqrt((1 + rho) / (1 - rho));
  }
  gnss.last_position_fix_t = f.t;
  return sigma;
}

// The traverse in the local plane of the anchor.
DrState Engine::Impl::dr_state() const {
  DrState d;
  if (!anchor.resolved) return d;
  d.e = traverse.e - anchor.e_m;
  d.n = traverse.n - anchor.n_m;
  d.var_e = traverse.relative_var_e() + anchor.sigma_m * anchor.sigma_m;
  d.var_n = traverse.relative_var_n() + anchor.sigma_m * anchor.sigma_m;
  d.cov_en = traverse.relative_cov_en();
  d.valid = true;
  return d;
}

// Without a control point the first trustworthy fix starts the traverse: three consecutive
// fixes, each within 10 m reported accuracy, consistent with each other.
void Engine::Impl::find_gnss_anchor(const GnssFix& f) {
  if (anchor.kind != Anchor::Kind::none) return;
  const bool good = std::isfinite(f.lat) && std::isfinite(f.lon) && std::isfinite(f.h_acc_m) &&
                    f.h_acc_m > 0 && f.h_acc_m <= kAnchorFixAccuracyM && std::abs(f.lat) <= 90 &&
                    std::abs(f.lon) <= 180;
  if (!good) {
    gnss.trusted_run = 0;
    return;
  }
  const GnssFix& last = gnss.last;
  if (gnss.trusted_run > 0) {
    const LocalPlane plane(last.lat, last.lon);
    const double allowed = f.h_acc_m + last.h_acc_m + kAnchorFixSpeedMS * (f.t - last.t);
    if (f.t - last.t > kAnchorFixGapS ||
        std::hypot(plane.east(f.lon), plane.north(f.lat)) > allowed)
      gnss.trusted_run = 0;
  }
  gnss.last = f;
  if (++gnss.trusted_run < kAnchorFixRun) return;
  anchor.kind = Anchor::Kind::gnss;
  anchor.t = f.t;
  anchor.lat = f.lat;
  anchor.lon = f.lon;
  anchor.alt = f.alt;
  anchor.sigma_m = f.h_acc_m;
  anchor.name = "first trusted GNSS fix";
}

}  // namespace traverse::engine
