#include "api/geojson.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "api/json_writer.hpp"
#include "base/utc_time.hpp"

namespace traverse::api {

namespace {

// Geographic coordinates to 1e-9° (0.1 mm), projected ones to 0.1 mm; the altitude (seed §6:
// barometric, relative to the start unless a known point gave it) to 1 mm.
void coords(JsonWriter& w, const geo::PlacedPoint& p, bool geographic, double z) {
  // "nan" or a number cut at the buffer's end would make the whole document unreadable.
  if (!std::isfinite(p.x) || !std::isfinite(p.y))
    throw std::runtime_error("a position to write is not finite (" + std::to_string(p.x) + ", " +
                             std::to_string(p.y) + ")");
  const int d = geographic ? 9 : 4;
  if (!std::isfinite(z)) z = 0.0;
  auto format = [&](char* out, std::size_t size) {
    return std::snprintf(out, size, "[%.*f,%.*f,%.3f]", d, p.x, d, p.y, z);
  };
  char buf[128];
  const int n = format(buf, sizeof buf);
  if (n < 0) throw std::runtime_error("a position could not be formatted");
  if (static_cast<std::size_t>(n) < sizeof buf) {
    w.raw_value(buf);
    return;
  }
  std::string big(static_cast<std::size_t>(n) + 1, '\0');  // the rare long one, written whole
  format(big.data(), big.size());
  big.pop_back();
  w.raw_value(big);
}

void point(JsonWriter& w, const geo::PlacedPoint& p, bool geographic, double z) {
  w.object("geometry", [&] {
    w.field("type", "Point");
    w.key("coordinates");
    coords(w, p, geographic, z);
  });
}

// Who walked, what was read, how far and when.
void session_properties(JsonWriter& w, const TrajectoryInfo& in) {
  const engine::EngineSummary& s = *in.summary;
  const engine::Session& ses = *in.session;
  w.field("kind", "trajectory");
  if (!ses.id.empty()) w.field("session_id", ses.id);
  if (!ses.device.id.empty()) w.field("device_id", ses.device.id);
  if (!ses.subject.id.empty()) w.field("subject_id", ses.subject.id);
  w.field("format", ses.format);
  w.field("mode", to_string(in.mode));
  w.field("steps", s.steps);
  // Swings of the device turned over in the hand, which the accelerometer took for steps.
  w.field("steps_while_handled", s.steps_while_handled);
  w.field("distance_m", s.distance_m);
  w.field("duration_s", s.duration_s);
  w.field("t_start", s.t_first);
  w.field("t_end", s.t_last);
  if (ses.t0_unix && std::isfinite(s.t_first)) {
    w.field("start_time", base::format_iso8601_utc(*ses.t0_unix + s.t_first));
    w.field("end_time", base::format_iso8601_utc(*ses.t0_unix + s.t_last));
  }
  w.field("disturbed_steps", s.disturbed_steps);
  w.object("steps_by_azimuth_source", [&] {
    for (const engine::AzimuthSource a :
         {engine::AzimuthSource::compass, engine::AzimuthSource::gyro, engine::AzimuthSource::fused,
          engine::AzimuthSource::held})
      w.field(to_string(a), s.steps_by_source[a]);
  });
  w.field("georeferenced", in.placement->georeferenced);
  w.field("crs", in.placement->crs);
  w.object("start", [&] {
    w.field("kind", to_string(s.anchor.kind));
    if (s.anchor.kind != engine::Anchor::Kind::none) {
      w.field("name", s.anchor.name);
      w.field("t", s.anchor.t);
      w.field("lat", s.anchor.lat);
      w.field("lon", s.anchor.lon);
      w.field("sigma_m", s.anchor.sigma_m);
    }
  });
}

void gyro_bias_properties(JsonWriter& w, const engine::EngineSummary& s) {
  w.field("source", s.gyro_bias_source);
  const double bias[3] = {s.gyro_bias_rad_s.x, s.gyro_bias_rad_s.y, s.gyro_bias_rad_s.z};
  w.numbers("rad_s", bias);
  w.field("still_periods", s.still_periods);
  w.field("residual_vertical_deg_s", s.heading_bias_residual_deg_s);
}

void magnetometer_properties(JsonWriter& w, const engine::EngineSummary& s) {
  w.field("method", s.mag_calibration);
  w.field("orientation_coverage", s.mag_coverage);
  w.field("restarts", s.mag_calibration_restarts);
  w.field("wmm_field_ut", s.wmm_field_ut);
  w.field("wmm_dip_deg", s.wmm_dip_deg);
  if (s.iron) {
    w.numbers("offset_ut", s.iron->offset);
    w.numbers("soft_iron", s.iron->soft);
    w.field("field_ut", s.iron->field_ut);
    w.field("residual_ut", s.iron->residual_ut);
  }
  // The fitted field's strength is far from the Earth's: the heading models a shared compass error.
  w.field("bent_field", s.shared_compass_error);
  if (s.horizontal) {
    w.field("x_scale", s.horizontal->x_scale);
    w.field("y_scale", s.horizontal->y_scale);
    w.field("x0_ut", s.horizontal->x0);
    w.field("y0_ut", s.horizontal->y0);
  }
}

// The heading's references: declination, misalignment, the building's grid and walls.
void heading_reference_properties(JsonWriter& w, const engine::EngineSummary& s) {
  w.object("declination", [&] {
    w.field("deg", s.declination_deg);
    w.field("source", s.declination_source);
  });
  w.object("misalignment", [&] {
    w.field("deg", s.misalignment_deg);
    w.field("source", s.misalignment_source);
    w.field("estimate_deg", s.misalignment_estimate_deg);
    w.field("axis_ratio", s.misalignment_axis_ratio);
  });
  if (std::isfinite(s.grid_azimuth_deg))
    w.object("building_grid", [&] {
      w.field("azimuth_deg", s.grid_azimuth_deg);
      w.field("aligned_steps", s.grid_aligned_steps);
      w.field("source", s.grid_learnt_sessions > 0 ? "learnt" : "given");
      if (s.grid_learnt_sessions > 0) w.field("learnt_from_sessions", s.grid_learnt_sessions);
    });
  if (s.walls)
    w.object("walls", [&] {
      w.field("azimuth_deg", s.walls->azimuth_deg());
      w.field("concentration", s.walls->concentration());
      w.field("straight_m", s.walls->straight_m);
    });
}

void gnss_properties(JsonWriter& w, const engine::EngineSummary& s,
                     const std::vector<engine::ScreenedFix>* fixes) {
  w.field("seen", s.fixes);
  w.field("accepted", s.fixes_accepted);
  w.field("position_updates", s.position_updates);
  w.field("step_model_updates", s.step_model_updates);
  w.field("heading_offset_updates", s.heading_offset_updates);
  w.field("heading_offset_deg", s.gnss_heading_offset_deg);
  w.field("heading_offset_sigma_deg", s.gnss_heading_offset_sigma_deg);
  w.field("heading_drift_deg_s", s.gnss_heading_drift_deg_s);
  w.field("heading_drift_sigma_deg_s", s.gnss_heading_drift_sigma_deg_s);
  if (!fixes) return;
  w.objects("fixes", *fixes, [&](const engine::ScreenedFix& f) {
    w.field("t", f.fix.t);
    w.field("lat", f.fix.lat);
    w.field("lon", f.fix.lon);
    w.field("h_acc_m", f.fix.h_acc_m);
    w.field("accepted", f.accepted);
    w.field("reason", f.reason);
    w.field("innovation_m", f.innovation_m);
  });
}

void altitude_properties(JsonWriter& w, const engine::EngineSummary& s) {
  w.field("barometer", s.barometer);
  w.field("storey_height_m", s.storey_height_m);
  w.field("start_height_m", s.start_height_m);
  w.field("steps_during_rides", s.steps_during_rides);
  w.objects("elevator_rides", s.elevator_rides, [&](const engine::ElevatorRide& ride) {
    w.field("t_start", ride.t_start);
    w.field("t_end", ride.t_end);
    w.field("height_m", ride.height_m);
  });
}

// What was calibrated and learnt: the sensors, the heading's references, the GNSS, the altitude
// and the step model.
void calibration_properties(JsonWriter& w, const TrajectoryInfo& in) {
  const engine::EngineSummary& s = *in.summary;
  w.object("calibration", [&] {
    w.object("gyro_bias", [&] { gyro_bias_properties(w, s); });
    w.object("magnetometer", [&] { magnetometer_properties(w, s); });
    heading_reference_properties(w, s);
    w.object("gnss", [&] { gnss_properties(w, s, in.fixes); });
    w.object("altitude", [&] { altitude_properties(w, s); });
    w.object("step_model", [&] {
      w.field("a_m", s.step_model.a_m);
      w.field("b_m_per_hz", s.step_model.b_m_per_hz);
      w.field("sigma_k", s.step_model.sigma_k);
      w.field("source", to_string(s.step_model_source));
    });
  });
}

void issue_properties(JsonWriter& w, const engine::EngineSummary& s) {
  w.objects("issues", s.issues, [&](const engine::ValidationIssue& i) {
    w.field("severity", i.severity == engine::Severity::error ? "error" : "warning");
    w.field("stream", i.stream);
    w.field("index", i.index);
    w.field("kind", i.kind);
    w.field("count", i.count);
    w.field("message", i.message);
  });
}

void summary_properties(JsonWriter& w, const TrajectoryInfo& in) {
  session_properties(w, in);
  calibration_properties(w, in);
  issue_properties(w, *in.summary);
}

// A CRS other than RFC 7946's, named the pre-RFC way.
void crs_member(JsonWriter& w, const geo::Placement& pl) {
  if (pl.georeferenced && pl.crs == "EPSG:4326") return;
  w.object("crs", [&] {
    w.field("type", "name");
    w.object("properties", [&] {
      w.field("name", pl.epsg > 0 ? "urn:ogc:def:crs:EPSG::" + std::to_string(pl.epsg) : pl.crs);
      w.field("description", pl.crs_name);
    });
  });
}

void step_feature(JsonWriter& w, const engine::Step& s, const geo::PlacedPoint& p, bool geographic,
                  const std::optional<double>& t0_unix) {
  w.open('{');
  w.field("type", "Feature");
  point(w, p, geographic, s.altitude_m);
  w.object("properties", [&] {
    w.field("index", s.index);
    w.field("t", s.t);
    if (t0_unix) w.field("time", base::format_iso8601_utc(*t0_unix + s.t));
    w.field("length_m", s.length_m);
    w.field("frequency_hz", s.frequency_hz);
    w.field("azimuth_deg", p.azimuth_deg);
    w.field("azimuth_source", to_string(s.azimuth_source));
    // In the output CRS's north like azimuth_deg; null where the sensor was not there.
    const double to_grid = p.azimuth_deg - s.azimuth_deg;
    w.field("compass_azimuth_deg", std::fmod(s.compass_azimuth_deg + to_grid + 720.0, 360.0));
    w.field("gyro_azimuth_deg", std::fmod(s.gyro_azimuth_deg + to_grid + 720.0, 360.0));
    w.field("disturbed", s.disturbed);
    w.field("sigma_e_m", p.sigma_e_m);
    w.field("sigma_n_m", p.sigma_n_m);
    w.field("rho_en", p.rho_en);
    w.field("sigma_azimuth_deg", s.sigma_azimuth_deg);
    w.field("sigma_length_m", s.sigma_length_m);
    w.field("motion", to_string(s.motion));
    w.field("altitude_m", s.altitude_m);
    w.field("altitude_datum", to_string(s.altitude_datum));
    w.field("vertical_mode", to_string(s.vertical_mode));
    w.key("floor");
    if (s.floor)
      w.value(*s.floor);
    else
      w.raw_value("null");
  });
  w.close('}');
}

// The LineString of the whole walk, its start included, with the summary as its properties.
void walk_feature(JsonWriter& w, const TrajectoryInfo& in, bool geographic) {
  const auto& steps = *in.steps;
  const auto& pl = *in.placement;
  w.open('{');
  w.field("type", "Feature");
  w.object("geometry", [&] {
    w.field("type", "LineString");
    w.key("coordinates");
    w.open('[');
    const double z0 = steps.empty() ? 0.0 : steps.front().altitude_m;
    coords(w, pl.start, geographic, z0);
    // A LineString needs two positions: a walk that never left its start repeats it.
    if (pl.steps.empty()) coords(w, pl.start, geographic, z0);
    for (std::size_t i = 0; i < pl.steps.size(); ++i)
      coords(w, pl.steps[i], geographic, steps[i].altitude_m);
    w.close(']');
  });
  w.object("properties", [&] { summary_properties(w, in); });
  w.close('}');
}

}  // namespace

std::string write_trajectory_geojson(const TrajectoryInfo& in) {
  const auto& steps = *in.steps;
  const auto& pl = *in.placement;
  const bool geographic =
      pl.georeferenced && (pl.crs == "EPSG:4326" || pl.crs == "OGC:CRS84" || pl.epsg == 4326);
  JsonWriter w;
  w.out().reserve(512 + steps.size() * 420);
  w.open('{');
  w.field("type", "FeatureCollection");
  crs_member(w, pl);
  w.key("features");
  w.open('[');
  for (std::size_t i = 0; i < steps.size(); ++i)
    step_feature(w, steps[i], pl.steps[i], geographic, in.session->t0_unix);
  walk_feature(w, in, geographic);
  w.close(']');
  w.close('}');
  w.out() += '\n';
  return w.take();
}

std::string write_trajectory_summary(const TrajectoryInfo& in) {
  JsonWriter w;
  w.open('{');
  summary_properties(w, in);
  w.close('}');
  return w.take();
}

}  // namespace traverse::api
