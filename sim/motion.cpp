#include "sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace traverse::sim {

namespace {

double smoothstep(double s) {  // C¹ ease, 0..1
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}
double smootherstep(double s) {  // C² ease, 0..1
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (s * (6 * s - 15) + 10);
}
double smootherstep_second(double s) {  // d²/ds² of smootherstep
  if (s <= 0 || s >= 1) return 0;
  return 60 * s * (2 * s * s - 3 * s + 1);
}

// Columns: the device's x, y, z axes in forward-left-up body coordinates.
const Mat3 kBeltMount{{0, 0, -1, -1, 0, 0, 0, 1, 0}};        // x right, y up, z backwards
const Mat3 kHandMount{{0, 1, 0, -1, 0, 0, 0, 0, 1}};         // x right, y forward, z up
const Mat3 kPocketMount{{0, 0, -1, 1, 0, 0, 0, -1, 0}};      // x left, y down, z backwards
const Mat3 kBackPocketMount{{0, 0, 1, 1, 0, 0, 0, 1, 0}};    // x left, y up, z forwards
const Mat3 kSwingingHandMount{{0, 1, 0, 0, 0, 1, 1, 0, 0}};  // x up, y forward, z left
const Mat3 kBagMount{{-1, 0, 0, 0, 0, 1, 0, 1, 0}};          // x backwards, y up, z left

// The limbs' swings in walking, from gait analysis:
// - the thigh: the hip flexes to ≈ 30° at the foot strike and extends to ≈ 10° at the other
//   foot's, a sagittal range of 40–45° a stride (Perry & Burnfield, Gait Analysis, 2nd ed.
//   2010, ch. 4; Winter, Biomechanics and Motor Control of Human Movement, 4th ed. 2009): a
//   pocket on it turns ±20° about the hip, 0.2 m below it (front) or 0.1 m (back, on the
//   buttock). Out of that plane the hip moves through ≈ 10–15° of abduction–adduction and as
//   much of rotation a stride (same sources): ±6° each.
// - the arm: it swings with the opposite leg (Pontzer et al. 2009, J. Exp. Biol. 212:523),
//   through ≈ 30–45° at the shoulder a stride, and the elbow flexes and extends with it by
//   another ≈ 20° (Perry & Burnfield ch. 8): a hand hanging at the side, and the phone in it,
//   swings ±30°, on ≈ 0.65 m from the shoulder (0.37 of the stature: upper arm, forearm and
//   half the hand in Drillis & Contini's segment lengths). The forearm's pronation and the
//   wrist's give turn it out of that plane too; with no published figure, ±8°, less than the
//   elbow's own swing.
// - a shoulder bag: a pendulum on its strap (≈ 0.4 m) driven by the hip's bob and sway; its
//   few degrees a stride have no published figure: ±5°, a small swing beside the others.
struct Swing {
  double sagittal_deg, out_of_plane_deg;
};
constexpr Swing kThigh{20.0, 6.0}, kArm{30.0, 8.0}, kBag{5.0, 0.0};

Placement belt() {
  return {"belt", "-z", kBeltMount, 1.0, 0.0, 1.0, 1.0, 1.0, 4.0, 1.5, 2.5, 0.0};
}

// A device carried on a limb: the pelvis's own turns (yaw, roll) carry it as they carry the
// belt, and the limb's swing is added to them (a thigh's swing is its segment's angle, the
// pelvis's tilt included).
Placement carried(std::string name, std::string forward_axis, const Mat3& mount, double height_m,
                  Swing swing, double lever_m, double phase_rad) {
  Placement p = belt();
  p.name = std::move(name);
  p.forward_axis = std::move(forward_axis);
  p.mount = mount;
  p.device_height_m = height_m;
  p.gait_pitch_deg = 0;
  p.limb_swing_deg = swing.sagittal_deg;
  p.limb_lever_m = lever_m;
  p.limb_phase_rad = phase_rad;
  p.limb_roll_deg = p.limb_yaw_deg = swing.out_of_plane_deg;
  return p;
}

}  // namespace

const std::vector<std::string>& placement_names() {
  static const std::vector<std::string> names{"belt",        "hand",          "pocket",
                                              "back-pocket", "swinging-hand", "bag"};
  return names;
}

Placement placement_named(std::string_view name) {
  if (name == "belt") return belt();
  if (name == "hand")
    return {"hand", "+y", kHandMount, 1.25, 20.0, 0.7, 0.8, 0.6, 1.5, 2.5, 2.0, 2.0};
  if (name == "pocket") return carried("pocket", "-z", kPocketMount, 0.75, kThigh, 0.2, 0.0);
  if (name == "back-pocket")
    return carried("back-pocket", "+z", kBackPocketMount, 0.85, kThigh, 0.1, 0.0);
  if (name == "swinging-hand")
    return carried("swinging-hand", "+y", kSwingingHandMount, 0.8, kArm, 0.65, kPi);
  if (name == "bag") {
    Placement p = carried("bag", "-x", kBagMount, 1.0, kBag, 0.4, 0.0);
    p.gait_pitch_deg = 1.5;  // it hangs from the trunk, which tilts as the belt does
    p.vertical_gain = 0.8;   // the strap's give softens the foot strike
    return p;
  }
  std::string names;
  for (const std::string& n : placement_names())
    names += (names.empty() ? "\"" : ", \"") + n + "\"";
  throw std::invalid_argument("placement: expected one of " + names + "; found \"" +
                              std::string(name) + "\"");
}

double Motion::Wave::at(double t) const {
  return amplitude_rad * std::sin(2 * kPi * frequency_hz * t + phase_rad);
}

Motion::Motion(WalkPlan plan, Placement placement, std::vector<Handling> handling, double hill_m,
               double misalignment_deg, double gravity_m_s2, Random& random)
    : plan_(std::move(plan)),
      placement_(std::move(placement)),
      handling_(std::move(handling)),
      heading_(plan_.heading),
      hill_m_(hill_m),
      misalignment_rad_(misalignment_deg * kDegree),
      gravity_(gravity_m_s2) {
  for (const PlannedStep& s : plan_.steps) step_begins_.push_back(s.t_begin);
  auto wave = [&](double amplitude_deg, double f_lo, double f_hi) {
    return Wave{amplitude_deg * kDegree, random.uniform(f_lo, f_hi), random.uniform(0, 2 * kPi)};
  };
  // Standing body sway: a few tenths of a degree below 1 Hz.
  sway_yaw_ = {wave(0.4, 0.03, 0.08)};
  sway_pitch_ = {wave(0.3, 0.15, 0.30), wave(0.15, 0.4, 0.7)};
  sway_roll_ = {wave(0.25, 0.15, 0.35), wave(0.1, 0.5, 0.8)};
  const double hand = placement_.hand_sway_deg;
  hand_yaw_ = {wave(0.75 * hand, 0.05, 0.12)};
  hand_pitch_ = {wave(hand, 0.10, 0.25), wave(0.3 * hand, 0.6, 0.9)};
  hand_roll_ = {wave(0.75 * hand, 0.08, 0.20)};
}

GaitPhase Motion::gait(double t) const {
  GaitPhase g;
  const auto it = std::upper_bound(step_begins_.begin(), step_begins_.end(), t);
  if (it == step_begins_.begin()) return g;
  const PlannedStep& s = plan_.steps[static_cast<std::size_t>(it - step_begins_.begin()) - 1];
  const double period = s.t_end - s.t_begin;
  g.step = s.index;
  g.motion = s.motion;
  g.u = (t - s.t_begin) / period;
  g.frequency_hz = s.frequency_hz;
  if (t < s.t_end) {
    g.active = true;
    g.ramp = s.bout_first ? smoothstep(g.u) : 1.0;  // no heel strike before the first step
    g.speed_mps = s.length_m / period;
  } else if (s.bout_last && g.u < 1.5) {
    g.active = true;  // the last foot strike rings down over half a step
    g.ramp = std::pow(1 - (g.u - 1) / 0.5, 2);
  }
  g.envelope = g.ramp * s.amplitude;
  return g;
}

double Motion::handled(const Handling& h, double t) const {
  if (t <= h.t_s || t >= h.end_s()) return 0;
  const double up = smootherstep((t - h.t_s) / h.rise_s);
  const double down = smootherstep((t - h.t_s - h.rise_s - h.hold_s) / h.rise_s);
  return up - down;
}

double Motion::lift_acceleration(double t) const {
  double a = 0;
  for (const Handling& h : handling_) {
    const double r2 = h.rise_s * h.rise_s;
    a += h.lift_m *
         (smootherstep_second((t - h.t_s) / h.rise_s) -
          smootherstep_second((t - h.t_s - h.rise_s - h.hold_s) / h.rise_s)) /
         r2;
  }
  return a;
}

double Motion::hand_intensity(double t) const {
  for (const auto& [begin, end] : plan_.bouts)
    if (t > begin && t < end + kSettleS)
      return smoothstep(t - begin) * (1 - smoothstep((t - end) / kSettleS));
  return 0;
}

double Motion::limb_angle(double t) const {
  if (placement_.limb_swing_deg == 0) return 0;
  const GaitPhase g = gait(t);
  // One swing there and back a stride; at the foot strikes the limb is at its extremes.
  return g.ramp * placement_.limb_swing_deg * kDegree *
         std::cos(kPi * (g.step + g.u) + placement_.limb_phase_rad);
}

Vec3 Motion::limb_offset(double t) const {
  const Vec3 down{0, 0, -placement_.limb_lever_m};  // the limb hanging, forward-left-up
  return rotation_z(kPi / 2 - heading(t)) * rotation_y(-limb_angle(t)) * down;
}

Vec3 Motion::limb_acceleration(double t) const {
  if (placement_.limb_lever_m == 0) return {0, 0, 0};
  // The second difference of the device's place on the lever: tangential and centripetal
  // together, and exactly what the attitude's swing implies.
  constexpr double h = 2e-3;
  return (1 / (h * h)) * (limb_offset(t + h) - 2.0 * limb_offset(t) + limb_offset(t - h));
}

double Motion::distance_at(double t) const {
  const auto it = std::upper_bound(step_begins_.begin(), step_begins_.end(), t);
  if (it == step_begins_.begin()) return 0;
  const PlannedStep& s = plan_.steps[static_cast<std::size_t>(it - step_begins_.begin()) - 1];
  const double u = std::min(1.0, (t - s.t_begin) / (s.t_end - s.t_begin));
  return s.distance_m - (1 - u) * s.length_m;
}

double Motion::ride_height(double t) const {
  double h = 0;
  for (const Ride& r : plan_.rides) h += r.height_m * smootherstep((t - r.t_start) / r.duration_s);
  return h;
}

double Motion::ride_acceleration(double t) const {
  double a = 0;
  for (const Ride& r : plan_.rides)
    a += r.height_m * smootherstep_second((t - r.t_start) / r.duration_s) /
         (r.duration_s * r.duration_s);
  return a;
}

double Motion::ground_height(double distance_m) const {
  if (plan_.distance_m <= 0) return 0;
  return hill_m_ * std::pow(std::sin(kPi * distance_m / plan_.distance_m), 2);
}

Vec3 Motion::position(double t) const {
  const auto it = std::upper_bound(step_begins_.begin(), step_begins_.end(), t);
  const double height = ground_height(distance_at(t)) + ride_height(t);
  if (it == step_begins_.begin()) {
    const Arrival& start = plan_.arrivals.front();
    return {start.e_m, start.n_m, height};
  }
  const PlannedStep& s = plan_.steps[static_cast<std::size_t>(it - step_begins_.begin()) - 1];
  const double u = std::min(1.0, (t - s.t_begin) / (s.t_end - s.t_begin));
  // On stairs the body rises (or falls) one stair per step, at an even pace along a flight.
  const double stairs = s.h0_m + u * (s.h1_m - s.h0_m);
  return {s.e0_m + u * (s.e1_m - s.e0_m), s.n0_m + u * (s.n1_m - s.n0_m), height + stairs};
}

Vec3 Motion::device_position(double t) const {
  Vec3 p = position(t);
  p[2] += placement_.device_height_m;
  for (const Handling& h : handling_) p[2] += h.lift_m * handled(h, t);
  return p;
}

Vec3 Motion::velocity(double t) const {
  const GaitPhase g = gait(t);
  if (g.speed_mps == 0) return {0, 0, 0};
  const PlannedStep& s = plan_.steps[static_cast<std::size_t>(g.step)];
  return {g.speed_mps * std::sin(s.azimuth_rad), g.speed_mps * std::cos(s.azimuth_rad), 0};
}

Motion::Angles Motion::angles(double t) const {
  const GaitPhase g = gait(t);
  const double stride = kPi * (g.step + g.u);  // half the step frequency: left, right, left
  const double w = hand_intensity(t);
  auto sum = [t](const std::vector<Wave>& waves) {
    double v = 0;
    for (const Wave& x : waves) v += x.at(t);
    return v;
  };
  Angles a{heading(t) + misalignment_rad_, placement_.nominal_pitch_deg * kDegree, 0};
  // The pelvis turns, tilts and rolls with the gait; amplitudes only ramp, so the angles stay
  // continuous across steps.
  a.yaw += g.ramp * placement_.gait_yaw_deg * kDegree * std::sin(stride);
  a.pitch_up += g.ramp * placement_.gait_pitch_deg * kDegree * std::cos(2 * kPi * g.u);
  a.pitch_up += limb_angle(t);
  const double out_of_plane = g.ramp * std::sin(stride + placement_.limb_phase_rad) * kDegree;
  a.roll += placement_.limb_roll_deg * out_of_plane;
  a.yaw += placement_.limb_yaw_deg * out_of_plane;
  a.roll += g.ramp * placement_.gait_roll_deg * kDegree * std::sin(stride);
  a.yaw += sum(sway_yaw_) + w * sum(hand_yaw_);
  a.pitch_up += sum(sway_pitch_) + w * sum(hand_pitch_);
  a.roll += sum(sway_roll_) + w * sum(hand_roll_);
  for (const Handling& h : handling_) {
    const double p = handled(h, t);
    a.yaw += p * h.yaw_deg * kDegree;
    a.pitch_up += p * h.pitch_deg * kDegree;
    a.roll += p * h.roll_deg * kDegree;
  }
  return a;
}

Mat3 Motion::attitude(double t) const {
  const Angles a = angles(t);
  // Yaw about up (east is 0 counter-clockwise, north is ψ = 0 clockwise), pitch about left
  // (positive tips the forward axis down, hence the minus), roll about forward.
  return rotation_z(kPi / 2 - a.yaw) * rotation_y(-a.pitch_up) * rotation_x(a.roll) *
         placement_.mount;
}

Vec3 Motion::angular_velocity(double t) const {
  // Ṙ = R [ω]×: the body-frame increment over ±h is I + 2h [ω]× to first order. Differencing the
  // attitude itself keeps the rate exactly consistent with it, whatever moves the device.
  constexpr double h = 1e-4;
  const Mat3 d = transpose(attitude(t - h)) * attitude(t + h);
  return {(d(2, 1) - d(1, 2)) / (4 * h), (d(0, 2) - d(2, 0)) / (4 * h),
          (d(1, 0) - d(0, 1)) / (4 * h)};
}

Vec3 Motion::specific_force(double t) const {
  const GaitPhase g = gait(t);
  const double psi = heading(t);
  const Vec3 forward{std::sin(psi), std::cos(psi), 0}, left{-std::cos(psi), std::sin(psi), 0};
  double a_forward = 0, a_left = 0, a_up = 0;
  if (g.active) {
    const double f = g.frequency_hz, x = 2 * kPi * g.u;
    // Amplitudes of forward walking: the centre of mass bobs ~2 cm at the step frequency
    // (2–4 m/s² at the foot strike), surges ~1.3 m/s² and sways from foot to foot at half the
    // step frequency.
    const double vertical =
        g.envelope * placement_.vertical_gain * std::pow(2 * kPi * f, 2) * 0.018;
    const double surge = g.envelope * placement_.forward_gain * 1.3 * std::pow(f / 1.8, 2);
    const double lateral_surge = g.envelope * placement_.lateral_gain * 1.3 * std::pow(f / 1.8, 2);
    const double sway = g.envelope * placement_.lateral_gain * std::pow(kPi * f, 2) * 0.022 *
                        std::sin(kPi * (g.step + g.u));
    switch (g.motion) {
      case engine::MotionType::backward:
        // The toes land first, softer. The body moving backwards is braked at the strike (pushed
        // forwards) and propelled backwards before it: the forward surge reversed.
        a_up = 0.8 * vertical *
               (std::cos(x) + 0.25 * std::cos(2 * x - 0.3) + 0.1 * std::cos(3 * x - 0.8));
        a_forward = -0.85 * surge * (-std::sin(x) + 0.3 * std::sin(2 * x + 0.4));
        a_left = sway;
        break;
      case engine::MotionType::side_left:
      case engine::MotionType::side_right: {
        // The surge is lateral, braked at each foot strike and pushed off before it; leading and
        // closing steps alternate (the closing push is weaker). The bob is shallower and the
        // pelvis rocks a little forwards and backwards instead of swaying.
        const double towards = g.motion == engine::MotionType::side_left ? 1.0 : -1.0;
        const double lead = g.step % 2 == 0 ? 1.15 : 0.85;
        a_up = 0.7 * vertical *
               (std::cos(x) + 0.3 * std::cos(2 * x - 0.5) + 0.1 * std::cos(3 * x - 1.0));
        a_left =
            towards * 0.9 * lead * lateral_surge * (-std::sin(x) + 0.25 * std::sin(2 * x + 0.4));
        a_forward = 0.25 * surge * std::sin(kPi * (g.step + g.u));
        break;
      }
      case engine::MotionType::stairs_up:
        // The leading foot is put on the next stair, then the body is lifted over it: more
        // vertical work, peaking after the contact, in two humps (lift, then the trailing
        // leg's push-off); little surge.
        a_up = 1.75 * vertical *
               (std::cos(x - 0.9) + 0.55 * std::cos(2 * x - 2.6) + 0.1 * std::cos(3 * x - 1.5));
        a_forward = 0.55 * surge * (-std::sin(x - 0.3) + 0.15 * std::sin(2 * x + 1.2));
        a_left = sway;
        break;
      case engine::MotionType::stairs_down:
        // The body drops onto the lower stair: a sharp landing (strong harmonics) after a
        // fall, and the slow forward motion (a stair's going per step) braked at the impact.
        a_up = 1.4 * vertical *
               (std::cos(x) + 0.75 * std::cos(2 * x - 0.3) + 0.45 * std::cos(3 * x - 0.6));
        a_forward = 0.45 * surge * (-std::sin(x) + 0.6 * std::sin(2 * x + 0.2));
        a_left = sway;
        break;
      case engine::MotionType::turning:
        // Feet lifted and put down a few centimetres away: a weak bob, no surge.
        a_up = 0.4 * vertical * (std::cos(x) + 0.3 * std::cos(2 * x - 0.6));
        a_left = 0.4 * sway;
        break;
      default:  // forward
        a_up =
            vertical * (std::cos(x) + 0.4 * std::cos(2 * x - 0.6) + 0.15 * std::cos(3 * x - 1.1));
        a_forward = surge * (-std::sin(x) + 0.3 * std::sin(2 * x + 0.4));
        a_left = sway;
        break;
    }
  }
  // Centripetal: a clockwise turn pulls towards the right of the displacement.
  if (g.motion == engine::MotionType::forward) {
    a_left -= g.speed_mps * heading_.rate(t);
  } else {
    const double c = g.speed_mps * heading_.rate(t), off = azimuth_offset_rad(g.motion);
    a_forward -= c * std::sin(off);
    a_left -= c * std::cos(off);
  }
  a_up += lift_acceleration(t) + ride_acceleration(t);
  const Vec3 specific =
      a_forward * forward + a_left * left + Vec3{0, 0, a_up + gravity_} + limb_acceleration(t);
  return transpose(attitude(t)) * specific;
}

}  // namespace traverse::sim
