#include "api/geojson.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "api/utc_time.hpp"

namespace traverse::api {

namespace {

// A small append-only JSON writer: the document is regular, and thousands of steps are cheaper
// written straight than built as a tree.
struct Out {
  std::string s;
  void raw(std::string_view v) { s.append(v); }
  void num(double v) {
    if (!std::isfinite(v)) {
      s.append("null");
      return;
    }
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  void fixed(double v, int decimals) {
    if (!std::isfinite(v)) {
      s.append("null");
      return;
    }
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    s.append(buf);
  }
  void str(std::string_view v) {
    s.push_back('"');
    for (char c : v) {
      switch (c) {
        case '"':
          s.append("\\\"");
          break;
        case '\\':
          s.append("\\\\");
          break;
        case '\n':
          s.append("\\n");
          break;
        case '\r':
          s.append("\\r");
          break;
        case '\t':
          s.append("\\t");
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            s.append(buf);
          } else {
            s.push_back(c);
          }
      }
    }
    s.push_back('"');
  }
  void key(std::string_view k) {
    str(k);
    s.push_back(':');
  }
  void kv(std::string_view k, double v) {
    key(k);
    num(v);
    s.push_back(',');
  }
  void kv(std::string_view k, std::string_view v) {
    key(k);
    str(v);
    s.push_back(',');
  }
  void kvb(std::string_view k, bool v) {
    key(k);
    raw(v ? "true" : "false");
    s.push_back(',');
  }
  void open(std::string_view k) {  // "k":{
    key(k);
    s.push_back('{');
  }
  void end() {  // closes an object opened with open(), and separates it from what follows
    close('}');
    s.push_back(',');
  }
  void array(std::string_view k, const double* v, int n) {
    key(k);
    s.push_back('[');
    for (int i = 0; i < n; ++i) {
      if (i) s.push_back(',');
      num(v[i]);
    }
    s.append("],");
  }
  void close(char c) {  // replaces a trailing comma
    if (!s.empty() && s.back() == ',')
      s.back() = c;
    else
      s.push_back(c);
  }
};

// Geographic coordinates to 1e-9° (0.1 mm), projected ones to 0.1 mm.
void coords(Out& o, const geo::PlacedPoint& p, bool geographic) {
  o.raw("[");
  o.fixed(p.x, geographic ? 9 : 4);
  o.raw(",");
  o.fixed(p.y, geographic ? 9 : 4);
  o.raw("]");
}

void summary_properties(Out& o, const TrajectoryInfo& in) {
  const EngineSummary& s = *in.summary;
  const Session& ses = *in.session;
  o.kv("kind", "trajectory");
  if (!ses.id.empty()) o.kv("session_id", ses.id);
  if (!ses.device.id.empty()) o.kv("device_id", ses.device.id);
  if (!ses.subject.id.empty()) o.kv("subject_id", ses.subject.id);
  o.kv("format", ses.format);
  o.kv("mode", in.mode);
  o.kv("steps", s.steps);
  o.kv("distance_m", s.distance_m);
  o.kv("duration_s", s.duration_s);
  o.kv("t_start", s.t_first);
  o.kv("t_end", s.t_last);
  if (ses.t0_unix && std::isfinite(s.t_first)) {
    o.kv("start_time", format_iso8601_utc(*ses.t0_unix + s.t_first));
    o.kv("end_time", format_iso8601_utc(*ses.t0_unix + s.t_last));
  }
  o.kv("disturbed_steps", s.disturbed_steps);
  o.open("steps_by_azimuth_source");
  for (int i = 0; i < 4; ++i) o.kv(to_string(static_cast<AzimuthSource>(i)), s.steps_by_source[i]);
  o.end();
  o.kvb("georeferenced", in.placement->georeferenced);
  o.kv("crs", in.placement->crs);
  o.open("start");
  o.kv("kind", to_string(s.anchor.kind));
  if (s.anchor.kind != Anchor::Kind::none) {
    o.kv("name", s.anchor.name);
    o.kv("t", s.anchor.t);
    o.kv("lat", s.anchor.lat);
    o.kv("lon", s.anchor.lon);
    o.kv("sigma_m", s.anchor.sigma_m);
  }
  o.end();

  o.open("calibration");
  o.open("gyro_bias");
  o.kv("source", s.gyro_bias_source);
  const double bias[3] = {s.gyro_bias_rad_s.x, s.gyro_bias_rad_s.y, s.gyro_bias_rad_s.z};
  o.array("rad_s", bias, 3);
  o.kv("still_periods", s.still_periods);
  o.kv("residual_vertical_deg_s", s.heading_bias_residual_deg_s);
  o.end();
  o.open("magnetometer");
  o.kv("method", s.mag_calibration);
  o.kv("orientation_coverage", s.mag_coverage);
  o.kv("wmm_field_ut", s.wmm_field_ut);
  o.kv("wmm_dip_deg", s.wmm_dip_deg);
  if (s.iron) {
    o.array("offset_ut", s.iron->offset.data(), 3);
    o.array("soft_iron", s.iron->soft.data(), 9);
    o.kv("field_ut", s.iron->field_ut);
    o.kv("residual_ut", s.iron->residual_ut);
  }
  if (s.horizontal) {
    o.kv("x_scale", s.horizontal->x_scale);
    o.kv("y_scale", s.horizontal->y_scale);
    o.kv("x0_ut", s.horizontal->x0);
    o.kv("y0_ut", s.horizontal->y0);
  }
  o.end();
  o.open("declination");
  o.kv("deg", s.declination_deg);
  o.kv("source", s.declination_source);
  o.end();
  o.open("misalignment");
  o.kv("deg", s.misalignment_deg);
  o.kv("source", s.misalignment_source);
  o.kv("estimate_deg", s.misalignment_estimate_deg);
  o.kv("axis_ratio", s.misalignment_axis_ratio);
  o.end();
  o.open("step_model");
  o.kv("a_m", s.step_model.a_m);
  o.kv("b_m_per_hz", s.step_model.b_m_per_hz);
  o.kv("sigma_k", s.step_model.sigma_k);
  o.kv("source", s.step_model_source);
  o.close('}');
  o.end();

  o.key("issues");
  o.raw("[");
  for (const auto& i : s.issues) {
    o.raw("{");
    o.kv("severity", i.severity == Severity::error ? "error" : "warning");
    o.kv("stream", i.stream);
    o.kv("index", static_cast<double>(i.index));
    o.kv("kind", i.kind);
    o.kv("count", static_cast<double>(i.count));
    o.kv("message", i.message);
    o.close('}');
    o.raw(",");
  }
  o.close(']');
  o.raw(",");
}

}  // namespace

std::string write_trajectory_geojson(const TrajectoryInfo& in) {
  const auto& steps = *in.steps;
  const auto& pl = *in.placement;
  const bool geographic =
      pl.georeferenced && (pl.crs == "EPSG:4326" || pl.crs == "OGC:CRS84" || pl.epsg == 4326);
  Out o;
  o.s.reserve(512 + steps.size() * 420);
  o.raw("{\"type\":\"FeatureCollection\",");
  if (!pl.georeferenced || pl.crs != "EPSG:4326") {
    o.key("crs");
    o.raw("{\"type\":\"name\",\"properties\":{");
    o.kv("name", pl.epsg > 0 ? "urn:ogc:def:crs:EPSG::" + std::to_string(pl.epsg) : pl.crs);
    o.kv("description", pl.crs_name);
    o.close('}');
    o.raw("},");
  }
  o.raw("\"features\":[");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& s = steps[i];
    const geo::PlacedPoint& p = pl.steps[i];
    o.raw("{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\",\"coordinates\":");
    coords(o, p, geographic);
    o.raw("},\"properties\":{");
    o.kv("index", s.index);
    o.kv("t", s.t);
    if (in.session->t0_unix) o.kv("time", format_iso8601_utc(*in.session->t0_unix + s.t));
    o.kv("length_m", s.length_m);
    o.kv("frequency_hz", s.frequency_hz);
    o.kv("azimuth_deg", p.azimuth_deg);
    o.kv("azimuth_source", to_string(s.azimuth_source));
    o.kvb("disturbed", s.disturbed);
    o.kv("sigma_e_m", p.sigma_e_m);
    o.kv("sigma_n_m", p.sigma_n_m);
    o.kv("rho_en", p.rho_en);
    o.kv("sigma_azimuth_deg", s.sigma_azimuth_deg);
    o.kv("sigma_length_m", s.sigma_length_m);
    o.close('}');
    o.raw("},");
  }
  o.raw("{\"type\":\"Feature\",\"geometry\":{\"type\":\"LineString\",\"coordinates\":[");
  coords(o, pl.start, geographic);
  if (pl.steps.empty()) {  // a LineString needs two positions: a walk that never left its start
    o.raw(",");
    coords(o, pl.start, geographic);
  }
  for (const auto& p : pl.steps) {
    o.raw(",");
    coords(o, p, geographic);
  }
  o.raw("]},\"properties\":{");
  summary_properties(o, in);
  o.close('}');
  o.raw("}]}\n");
  return std::move(o.s);
}

}  // namespace traverse::api
