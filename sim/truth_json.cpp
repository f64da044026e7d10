#include "api/json_writer.hpp"
#include "sim/simulator.hpp"

namespace traverse::sim {

namespace {

using api::JsonWriter;

template <class Items, class Get>
void column(JsonWriter& w, std::string_view k, const Items& items, Get get) {
  w.key(k);
  w.open('[');
  for (const auto& item : items) w.value(get(item));
  w.close(']');
}

void intervals(JsonWriter& w, std::string_view k, const Intervals& v) {
  w.key(k);
  w.open('[');
  for (const auto& [a, b] : v) {
    w.open('[');
    w.value(a);
    w.value(b);
    w.close(']');
  }
  w.close(']');
}

}  // namespace

std::string truth_to_json(const Truth& t) {
  JsonWriter w;
  w.open('{');
  w.field("scenario", t.scenario);
  w.field("lat0", t.lat0);
  w.field("lon0", t.lon0);
  w.field("h0", t.h0);
  w.field("t0_unix", t.t0_unix);
  w.object("field", [&] {
    w.field("north_nt", t.field.north_nt);
    w.field("east_nt", t.field.east_nt);
    w.field("down_nt", t.field.down_nt);
  });
  w.field("placement", t.placement);
  w.field("forward_axis", t.forward_axis);
  w.field("misalignment_deg", t.misalignment_deg);
  w.field("device_height_m", t.device_height_m);
  w.field("height_m", t.height_m);
  w.field("step_a", t.step_a);
  w.field("step_b", t.step_b);
  w.field("step_sigma_m", t.step_sigma_m);
  w.field("gravity_m_s2", t.gravity_m_s2);
  w.field("duration_s", t.duration_s);
  w.field("distance_m", t.distance_m);
  w.numbers("gyro_bias_rad_s", t.gyro_bias_rad_s);
  w.numbers("accel_bias_m_s2", t.accel_bias_m_s2);
  w.numbers("hard_iron_ut", t.hard_iron_ut);
  w.numbers("soft_iron", t.soft_iron);
  intervals(w, "disturbed", t.disturbed);
  intervals(w, "gnss_outages", t.gnss_outages);
  intervals(w, "still", t.still);
  w.object("steps", [&] {  // columnar, like the session streams
    column(w, "t", t.steps, [](const TruthStep& s) { return s.t; });
    column(w, "e_m", t.steps, [](const TruthStep& s) { return s.e_m; });
    column(w, "n_m", t.steps, [](const TruthStep& s) { return s.n_m; });
    column(w, "length_m", t.steps, [](const TruthStep& s) { return s.length_m; });
    column(w, "azimuth_deg", t.steps, [](const TruthStep& s) { return s.azimuth_deg; });
    column(w, "frequency_hz", t.steps, [](const TruthStep& s) { return s.frequency_hz; });
    column(w, "motion", t.steps, [](const TruthStep& s) { return to_string(s.motion); });
  });
  w.object("path", [&] {
    column(w, "t", t.path, [](const TruthSample& s) { return s.t; });
    column(w, "e_m", t.path, [](const TruthSample& s) { return s.e_m; });
    column(w, "n_m", t.path, [](const TruthSample& s) { return s.n_m; });
    column(w, "u_m", t.path, [](const TruthSample& s) { return s.u_m; });
    column(w, "heading_deg", t.path, [](const TruthSample& s) { return s.heading_deg; });
  });
  w.close('}');
  return w.take();
}

}  // namespace traverse::sim
