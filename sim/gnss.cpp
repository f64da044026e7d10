#include <algorithm>
#include <cmath>

#include "sim/sensors.hpp"

namespace traverse::sim {

namespace {

bool visible(const Script& script, const Vec3& at) {
  if (script.gnss_everywhere) return true;
  for (const Waypoint& w : script.route)
    if (w.gnss && std::hypot(at[0] - w.e_m, at[1] - w.n_m) <= script.gnss_radius_m) return true;
  return false;
}

}  // namespace

GnssRecord synthesise_gnss(const Motion& motion, const Script& script, const LocalFrame& frame,
                           double first_fix_s, Random& random) {
  GnssRecord r;
  engine::GnssSeries& s = r.series;
  // Errors are first-order Gauss–Markov (τ = 30 s), not white: consecutive fixes wander together,
  // as a real receiver's do. Its errors are the atmosphere's residual delays (changing over
  // minutes) and multipath (for a walking antenna, over seconds to tens of seconds), and its own
  // carrier-smoothing filter carries both from one epoch to the next; the Gauss–Markov process
  // is the usual model of such errors (Brown & Hwang, Introduction to Random Signals and Applied
  // Kalman Filtering). A walk therefore averages them only over several τ. h_acc is a 68 %
  // radius (Android's accuracy): for a circular normal error, 1.515 σ per axis, so the outdoor
  // walks' 3–5 m are σ ≈ 2–3.3 m an axis, an RMS of 3–4.7 m horizontally.
  const double rho = std::exp(-1.0 / 30.0);
  const double mid = 0.5 * (script.h_acc_min_m + script.h_acc_max_m);
  const double spread = 0.5 * (script.h_acc_max_m - script.h_acc_min_m);
  double accuracy_drift = 0;
  Vec3 error{0, 0, 0};
  bool tracking = false;
  double outage_begin = -1, last_missing = 0;
  for (double nominal = first_fix_s; nominal <= motion.duration(); nominal += 1.0) {
    const double t = nominal + random.normal(0, 0.002);
    accuracy_drift = 0.9 * accuracy_drift + random.normal(0, 0.25 * spread);
    const double h_acc = std::clamp(mid + accuracy_drift, script.h_acc_min_m, script.h_acc_max_m);
    const double v_acc = 1.6 * h_acc;
    const Vec3 truth = motion.device_position(t);
    if (!visible(script, truth)) {
      if (!s.empty()) {  // before the first fix the receiver is still acquiring: not an outage
        if (outage_begin < 0) outage_begin = t;
        last_missing = t;
      }
      tracking = false;
      continue;
    }
    if (outage_begin >= 0) r.outages.emplace_back(outage_begin, last_missing);
    outage_begin = -1;
    const double sigma = h_acc / 1.515;
    for (std::size_t k = 0; k < 3; ++k) {
      const double sk = k == 2 ? v_acc : sigma;
      error[k] = tracking ? rho * error[k] + std::sqrt(1 - rho * rho) * random.normal(0, sk)
                          : random.normal(0, sk);  // a new acquisition forgets the old error
    }
    tracking = true;
    const auto geodetic =
        frame.to_geodetic(truth[0] + error[0], truth[1] + error[1], truth[2] + error[2]);
    const Vec3 v = motion.velocity(t);
    const double speed = std::max(0.0, norm(v) + random.normal(0, 0.15));
    double course = engine::kNaN;
    if (speed > 0.5) {
      course = std::atan2(v[0], v[1]) / kDegree + random.normal(0, 4.0);
      course = std::fmod(course + 720.0, 360.0);
    }
    s.t.push_back(t);
    s.lat.push_back(geodetic[0]);
    s.lon.push_back(geodetic[1]);
    s.alt.push_back(geodetic[2]);
    s.h_acc_m.push_back(h_acc);
    s.v_acc_m.push_back(v_acc);
    s.speed_mps.push_back(speed);
    s.course_deg.push_back(course);
  }
  if (outage_begin >= 0) r.outages.emplace_back(outage_begin, last_missing);
  return r;
}

}  // namespace traverse::sim
