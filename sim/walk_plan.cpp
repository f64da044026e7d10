#include "sim/walk_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/rotation.hpp"

namespace traverse::sim {

double StepModel::sigma(double f) const {
  return sigma_ref_m * std::sqrt(f_ref_hz / f);
}

namespace {

class Planner {
 public:
  Planner(const Script& script, const StepModel& model, Random& random)
      : script_(script), model_(model), random_(random) {}

  WalkPlan run() {
    if (script_.route.empty())
      throw std::logic_error("scenario '" + script_.name + "' has no route");
    heading_ = script_.initial_azimuth_deg * kDegree;
    knot(0, 0.0);
    stand(script_.still_s);
    if (script_.spin_s > 0) {
      t_ += script_.spin_s;
      heading_ += script_.spin_deg * kDegree;
      knot(t_, 0.0);
      stand(script_.settle_s);
    }
    e_ = script_.route.front().e_m;
    n_ = script_.route.front().n_m;
    arrive(script_.route.front());
    for (std::size_t k = 1; k < script_.route.size(); ++k) {
      const Waypoint& w = script_.route[k];
      walk_to(w);
      const bool last = k + 1 == script_.route.size();
      if (last || w.stop_s > 0 || w.turn_deg != 0) end_bout();
      arrive(w);
      if (!last && w.stop_s > 0) stand(w.stop_s);
      if (!last && w.elevator_m != 0) ride(w.elevator_m, w.elevator_s);
      if (!last && w.turn_deg != 0) {
        turn_on_spot(w.turn_deg * kDegree);
        stand(w.turn_settle_s);
      }
    }
    stand(script_.final_still_s);
    for (const Handling& h : script_.handling) untouch(h.t_s - 0.2, h.end_s() + 0.5);
    plan_.duration_s = t_;
    plan_.distance_m = distance_;
    return std::move(plan_);
  }

 private:
  void knot(double t, double rate) { plan_.heading.push_back({t, heading_, rate}); }

  // Doors close, the car moves, doors open: standing throughout, not still (the car
  // accelerates).
  void ride(double height_m, double seconds) {
    const double doors_s = 2;
    stand(doors_s);
    plan_.rides.push_back({t_, seconds, height_m});
    t_ += seconds;
    knot(t_, 0.0);
    stand(doors_s);
  }

  void stand(double seconds) {
    if (seconds <= 0) return;
    // Still starts once the last bout has settled.
    const double from = plan_.steps.empty() || !plan_.steps.back().bout_last
                            ? t_
                            : std::max(t_, plan_.steps.back().t_end + kSettleS);
    t_ += seconds;
    knot(t_, 0.0);
    if (t_ > from) plan_.still.emplace_back(from, t_);
  }

  // A handled device is not still: cut [from, to] out of the still periods.
  void untouch(double from, double to) {
    std::vector<std::pair<double, double>> kept;
    for (const auto& [a, b] : plan_.still) {
      if (from > a) kept.emplace_back(a, std::min(b, from));
      if (to < b) kept.emplace_back(std::max(a, to), b);
    }
    std::erase_if(kept, [](const auto& p) { return p.second <= p.first; });
    plan_.still = std::move(kept);
  }

  void arrive(const Waypoint& w) {
    plan_.arrivals.push_back({w.name, t_, e_, n_, w.control_point});
  }

  void end_bout() {
    if (plan_.steps.empty() || plan_.steps.back().bout_last) return;
    plan_.steps.back().bout_last = true;
    plan_.bouts.emplace_back(bout_begin_, t_);
    knot(t_, 0.0);
  }

  double next_frequency() {
    drift_ = 0.8 * drift_ + random_.normal(0, 0.03);
    return std::clamp(leg_frequency_ + drift_, model_.frequency_min_hz, model_.frequency_max_hz);
  }

  double natural_length(double f) { return model_.length(f) + random_.normal(0, model_.sigma(f)); }

  void step(double azimuth, double length, double f) {
    step_as(engine::MotionType::forward, azimuth, azimuth, length, f, 0.0);
  }

  // One step facing `facing` that moves `length` towards `azimuth` and climbs `rise`.
  void step_as(engine::MotionType motion, double facing, double azimuth, double length, double f,
               double rise) {
    PlannedStep s;
    s.index = static_cast<int>(plan_.steps.size());
    s.t_begin = t_;
    s.t_end = t_ + 1.0 / f;
    s.e0_m = e_;
    s.n0_m = n_;
    e_ += length * std::sin(azimuth);
    n_ += length * std::cos(azimuth);
    s.e1_m = e_;
    s.n1_m = n_;
    s.length_m = length;
    s.frequency_hz = f;
    s.azimuth_rad = azimuth;
    s.motion = motion;
    s.facing_rad = facing;
    s.h0_m = height_;
    height_ += rise;
    s.h1_m = height_;
    s.amplitude = std::clamp(random_.normal(1.0, 0.08), 0.8, 1.2);
    distance_ += length;
    s.distance_m = distance_;
    s.bout_first = plan_.steps.empty() || plan_.steps.back().bout_last;
    if (s.bout_first) bout_begin_ = t_;
    heading_ = facing;
    plan_.heading.push_back({0.5 * (s.t_begin + s.t_end), facing});
    t_ = s.t_end;
    plan_.steps.push_back(s);
  }

  // Azimuth towards the waypoint, unwrapped to the nearest turn from the present heading.
  double aim(const Waypoint& w) const {
    const double a = std::atan2(w.e_m - e_, w.n_m - n_);
    return a + 2 * kPi * std::round((heading_ - a) / (2 * kPi));
  }

  void walk_to(const Waypoint& w) {
    if (w.motion != engine::MotionType::forward) {
      walk_as(w);
      return;
    }
    leg_frequency_ = random_.uniform(1.70, 1.95);
    const double start = heading_, turn = aim(w) - start;
    const int corner =
        std::abs(turn) < 5 * kDegree
            ? 0
            : std::clamp(static_cast<int>(std::lround(std::abs(turn) / (30 * kDegree))), 2, 4);
    for (int j = 1; j <= corner; ++j) {
      const double f = next_frequency();
      step(start + turn * (j - 0.5) / corner, natural_length(f), f);
    }
    const double de = w.e_m - e_, dn = w.n_m - n_, distance = std::hypot(de, dn);
    if (distance < 3.0)
      throw std::logic_error("scenario '" + script_.name + "': waypoint '" + w.name +
                             "' is too close to the previous one for a corner");
    const double azimuth = aim(w);
    const int n =
        std::max(1, static_cast<int>(std::lround(distance / model_.length(leg_frequency_))));
    std::vector<double> frequency(static_cast<std::size_t>(n)), length(frequency.size());
    double natural_total = 0;
    for (std::size_t i = 0; i < frequency.size(); ++i) {
      frequency[i] = next_frequency();
      length[i] = natural_length(frequency[i]);
      natural_total += length[i];
    }
    // Scale the leg's steps (by well under a percent on a long leg) so it ends on the waypoint.
    const double scale = distance / natural_total;
    for (std::size_t i = 0; i < frequency.size(); ++i)
      step(azimuth, length[i] * scale, frequency[i]);
    e_ = w.e_m;  // remove rounding residue
    n_ = w.n_m;
    plan_.steps.back().e1_m = e_;
    plan_.steps.back().n1_m = n_;
  }

  // Gaits other than forward walking: slower, shorter steps (backwards and sideways the walker
  // is cautious; a stair is one step), as the literature on backward and lateral gait reports.
  struct Gait {
    double frequency_factor, length_factor;
  };
  static Gait gait_of(engine::MotionType m) {
    switch (m) {
      case engine::MotionType::backward:
        return {0.88, 0.60};
      case engine::MotionType::side_left:
      case engine::MotionType::side_right:
        return {0.92, 0.50};
      case engine::MotionType::stairs_up:
        return {0.85, 1.0};
      case engine::MotionType::stairs_down:
        return {0.95, 1.0};
      case engine::MotionType::turning:
        return {0.85, 0.0};
      default:
        return {1.0, 1.0};
    }
  }

  // A leg walked backwards, sideways or on stairs: facing so that the motion leads to the
  // waypoint (a turn on the spot first if the walker faces otherwise), no corner steps.
  void walk_as(const Waypoint& w) {
    const engine::MotionType m = w.motion;
    if (m == engine::MotionType::turning || m == engine::MotionType::standing)
      throw std::logic_error("scenario '" + script_.name + "': waypoint '" + w.name +
                             "': a leg is walked, not turned or stood");
    const double de = w.e_m - e_, dn = w.n_m - n_, distance = std::hypot(de, dn);
    if (distance < 0.5)
      throw std::logic_error("scenario '" + script_.name + "': waypoint '" + w.name +
                             "' is too close to the previous one");
    const double azimuth = std::atan2(de, dn);
    double facing = azimuth - azimuth_offset_rad(m);
    facing += 2 * kPi * std::round((heading_ - facing) / (2 * kPi));
    if (std::abs(facing - heading_) > 5 * kDegree) turn_on_spot(facing - heading_);
    heading_ = facing;
    const Gait g = gait_of(m);
    const bool stairs = m == engine::MotionType::stairs_up || m == engine::MotionType::stairs_down;
    const double rise = m == engine::MotionType::stairs_up ? kStairRiseM
                        : stairs                           ? -kStairRiseM
                                                           : 0.0;
    leg_frequency_ = random_.uniform(1.70, 1.95);
    const double nominal = stairs ? kStairGoingM : g.length_factor * model_.length(leg_frequency_);
    const int n = std::max(1, static_cast<int>(std::lround(distance / nominal)));
    std::vector<double> frequency(static_cast<std::size_t>(n)), length(frequency.size());
    double natural_total = 0;
    for (std::size_t i = 0; i < frequency.size(); ++i) {
      const double f = next_frequency();
      frequency[i] = g.frequency_factor * f;
      length[i] = stairs ? kStairGoingM : g.length_factor * natural_length(f);
      natural_total += length[i];
    }
    const double scale = distance / natural_total;  // every stair the same going
    for (std::size_t i = 0; i < frequency.size(); ++i)
      step_as(m, facing, azimuth, length[i] * scale, frequency[i], rise);
    e_ = w.e_m;
    n_ = w.n_m;
    plan_.steps.back().e1_m = e_;
    plan_.steps.back().n1_m = n_;
  }

  // Turning on the spot by `delta` (clockwise, rad) in small steps of 30–45° that do not move
  // the walker: a bout of its own.
  void turn_on_spot(double delta) {
    end_bout();
    const double start = heading_;
    leg_frequency_ = random_.uniform(1.70, 1.95);
    const double per_step = random_.uniform(30, 45) * kDegree;
    const int n = std::max(2, static_cast<int>(std::lround(std::abs(delta) / per_step)));
    const double f_factor = gait_of(engine::MotionType::turning).frequency_factor;
    for (int j = 1; j <= n; ++j) {
      const double f = f_factor * next_frequency();
      step_as(engine::MotionType::turning, start + delta * (j - 0.5) / n, start + delta * j / n,
              0.0, f, 0.0);
    }
    heading_ = start + delta;
    end_bout();
  }

  const Script& script_;
  const StepModel& model_;
  Random& random_;
  WalkPlan plan_;
  double t_ = 0, heading_ = 0, e_ = 0, n_ = 0, distance_ = 0, height_ = 0;
  double leg_frequency_ = 1.8, drift_ = 0, bout_begin_ = 0;
};

}  // namespace

WalkPlan plan_walk(const Script& script, const StepModel& model, Random& random) {
  return Planner(script, model, random).run();
}

}  // namespace traverse::sim
