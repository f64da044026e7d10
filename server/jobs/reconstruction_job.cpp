// Upload → Session → reconstruction → rows: the one path every upload and job takes, the same as
// `traverse reconstruct` (so the stored trajectory document is the one the CLI writes).
#include "server/jobs/reconstruction_job.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "api/geojson.hpp"
#include "api/json_limits.hpp"
#include "api/parse_error.hpp"
#include "api/session_format.hpp"
#include "engine/engine.hpp"
#include "engine/step_length.hpp"
#include "engine/validation.hpp"
#include "geo/reconstruct_walk.hpp"

namespace traverse::server {
namespace {

using nlohmann::json;

std::optional<double> finite_or_none(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

// Reads an optional number member within [lo, hi].
bool take_number(const json& j, const char* name, double lo, double hi, std::optional<double>& out,
                 std::string& error) {
  const auto it = j.find(name);
  if (it == j.end() || it->is_null()) return true;
  if (!it->is_number()) {
    error = std::string(name) + ": expected a number, found " + std::string(it->type_name());
    return false;
  }
  const double v = it->get<double>();
  if (!(v >= lo && v <= hi)) {
    error = std::string(name) + ": expected a number between " + json(lo).dump() + " and " +
            json(hi).dump() + ", found " + it->dump();
    return false;
  }
  out = v;
  return true;
}

bool only_known_members(const json& j, std::string& error) {
  static const char* known[] = {"mode",
                                "height_m",
                                "leg_length_m",
                                "step_model",
                                "declination_deg",
                                "grid_azimuth_deg",
                                "storey_height_m",
                                "learn_walls",
                                "subject"};
  for (const auto& [k, v] : j.items()) {
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok) {
      error = "parameters: unknown member '" + api::text_excerpt(k) +
              "' (expected mode, subject, height_m, leg_length_m, step_model, "
              "declination_deg, grid_azimuth_deg, storey_height_m, learn_walls)";
      return false;
    }
  }
  return true;
}

bool take_mode(const json& j, ReconstructionParams& p, std::string& error) {
  const auto it = j.find("mode");
  if (it == j.end()) return true;
  const auto mode =
      it->is_string() ? engine::mode_from_string(it->get<std::string>()) : std::nullopt;
  if (!mode) {
    error = "mode: expected \"post\" or \"realtime\", found " + api::json_excerpt(*it);
    return false;
  }
  p.mode = *mode;
  return true;
}

bool take_learn_walls(const json& j, ReconstructionParams& p, std::string& error) {
  const auto it = j.find("learn_walls");
  if (it == j.end() || it->is_null()) return true;
  if (!it->is_boolean()) {
    error = "learn_walls: expected true or false, found " + api::json_excerpt(*it);
    return false;
  }
  p.learn_walls = it->get<bool>();
  return true;
}

// "subject" may carry height and leg length, as PUT /subjects does; top-level members win
// (they are read after it).
bool take_subject(const json& j, ReconstructionParams& p, std::string& error) {
  if (!j.contains("subject")) return true;
  if (!j["subject"].is_object()) {
    error = "subject: expected an object {\"height_m\", \"leg_length_m\"}, found " +
            api::json_excerpt(j["subject"]);
    return false;
  }
  return take_number(j["subject"], "height_m", engine::kMinHeightM, engine::kMaxHeightM, p.height_m,
                     error) &&
         take_number(j["subject"], "leg_length_m", engine::kMinLegLengthM, engine::kMaxLegLengthM,
                     p.leg_length_m, error);
}

bool take_numbers(const json& j, ReconstructionParams& p, std::string& error) {
  return take_number(j, "height_m", engine::kMinHeightM, engine::kMaxHeightM, p.height_m, error) &&
         take_number(j, "leg_length_m", engine::kMinLegLengthM, engine::kMaxLegLengthM,
                     p.leg_length_m, error) &&
         take_number(j, "declination_deg", -180, 180, p.declination_deg, error) &&
         take_number(j, "grid_azimuth_deg", -360, 360, p.grid_azimuth_deg, error) &&
         take_number(j, "storey_height_m", 1.5, 10, p.storey_height_m, error);
}

// Both coefficients of length = a + b f, giving a plausible step at a usual cadence.
bool take_step_model(const json& j, ReconstructionParams& p, std::string& error) {
  const auto it = j.find("step_model");
  if (it == j.end() || it->is_null()) return true;
  if (!it->is_object()) {
    error = "step_model: expected an object {\"a_m\": …, \"b_m_per_hz\": …}";
    return false;
  }
  if (!take_number(*it, "a_m", -2, 2, p.step_a_m, error) ||
      !take_number(*it, "b_m_per_hz", -1, 1, p.step_b_m_per_hz, error))
    return false;
  if (!p.step_a_m || !p.step_b_m_per_hz) {
    error = "step_model: expected both a_m and b_m_per_hz";
    return false;
  }
  const double at_18 = *p.step_a_m + 1.8 * *p.step_b_m_per_hz;
  if (!(at_18 > 0.2 && at_18 < 1.5)) {
    error =
        "step_model: a_m + 1.8 b_m_per_hz (the step at 1.8 Hz) must be between 0.2 and "
        "1.5 m, found " +
        json(at_18).dump();
    return false;
  }
  return true;
}

}  // namespace

std::optional<ReconstructionParams> parse_params(std::string_view text, std::string& error) {
  ReconstructionParams p;
  if (text.empty()) return p;
  if (const auto deep = api::json_too_deep(text)) {
    error = std::string("parameters: ") + deep->what();
    return std::nullopt;
  }
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "parameters: expected a JSON object";
    return std::nullopt;
  }
  if (!only_known_members(j, error) || !take_mode(j, p, error) || !take_learn_walls(j, p, error) ||
      !take_subject(j, p, error) || !take_numbers(j, p, error) || !take_step_model(j, p, error))
    return std::nullopt;
  return p;
}

std::string params_json(const ReconstructionParams& p) {
  json j = json::object();
  j["mode"] = to_string(p.mode);
  auto put = [&](const char* k, const std::optional<double>& v) {
    if (v) j[k] = *v;
  };
  put("height_m", p.height_m);
  put("leg_length_m", p.leg_length_m);
  put("declination_deg", p.declination_deg);
  put("grid_azimuth_deg", p.grid_azimuth_deg);
  put("storey_height_m", p.storey_height_m);
  if (!p.learn_walls) j["learn_walls"] = false;
  if (p.step_a_m && p.step_b_m_per_hz)
    j["step_model"] = {{"a_m", *p.step_a_m}, {"b_m_per_hz", *p.step_b_m_per_hz}};
  return j.dump();
}

std::optional<ParsedUpload> parse_upload(std::string_view bytes, std::string_view format,
                                         InputError& error, const api::InflateBudget& budget) {
  ParsedUpload up;
  try {
    // Stored under one name per format, whatever alias the client used.
    up.format = format == "auto" || format.empty() || format == "sensorlogger"
                    ? api::detect_format(bytes)
                : format == "traverse-session/1" ? std::string("native")
                                                 : std::string(format);
    api::ParsedSession parsed = api::parse_session(bytes, up.format, budget);
    up.session = std::move(parsed.session);
    up.notes = std::move(parsed.notes);
  } catch (const api::ParseError& e) {
    error = {400, e.what()};
    return std::nullopt;
  } catch (const std::exception& e) {
    error = {400, e.what()};
    return std::nullopt;
  }
  const engine::ValidationReport report = validate(up.session);
  if (!report.usable()) {
    error = {422, report.first_error()};
    return std::nullopt;
  }
  return up;
}

db::SessionResult reconstruct_session(engine::Session session, const ReconstructionParams& params,
                                      const std::optional<db::SubjectRecord>& subject,
                                      std::optional<db::SubjectRecord>* learnt,
                                      const engine::WallEvidence& building_walls) {
  if (subject) {
    if (subject->height_m && !std::isfinite(session.subject.height_m))
      session.subject.height_m = *subject->height_m;
    if (subject->leg_length_m && !std::isfinite(session.subject.leg_length_m))
      session.subject.leg_length_m = *subject->leg_length_m;
  }
  geo::WalkOptions options;
  options.mode = params.mode;
  options.height_m = params.height_m;
  options.leg_length_m = params.leg_length_m;
  options.declination_deg = params.declination_deg;
  // The parameters' step model, else the one the subject's earlier walks taught.
  if (params.step_a_m && params.step_b_m_per_hz)
    options.step_model = geo::walker_step_model(*params.step_a_m, *params.step_b_m_per_hz);
  else if (subject && subject->step_a_m && subject->step_b_m_per_hz)
    options.step_model = geo::walker_step_model(*subject->step_a_m, *subject->step_b_m_per_hz);
  options.grid_azimuth_deg = params.grid_azimuth_deg;
  if (params.learn_walls) options.walls = &building_walls;
  options.storey_height_m = params.storey_height_m;

  const geo::PlacedWalk walk = geo::reconstruct_walk(session, options);
  const engine::Reconstruction& r = walk.reconstruction;
  db::SessionResult out = result_rows(session, r, walk.placement, params.mode, walk.field_note);
  if (learnt && r.summary.step_model_adapted) {
    db::SubjectRecord s = subject.value_or(db::SubjectRecord{});
    s.id = session.subject.id;
    s.step_a_m = r.summary.step_model.a_m;
    s.step_b_m_per_hz = r.summary.step_model.b_m_per_hz;
    s.sessions_learnt += 1;
    *learnt = s;
  }
  return out;
}

namespace {

// A walk's times (seconds since t0) on the UTC clock, once the session knows its t0.
struct UnixClock {
  std::optional<double> t0;
  std::optional<double> at(double t) const {
    if (!t0) return std::nullopt;
    return *t0 + t;
  }
};

// One row per step: the engine's step where `placement` puts it.
std::vector<db::StepRow> step_rows(const std::vector<engine::Step>& steps,
                                   const geo::Placement& placement, const UnixClock& clock) {
  std::vector<db::StepRow> rows;
  rows.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const engine::Step& s = steps[i];
    const geo::PlacedPoint& p = placement.steps[i];
    db::StepRow row;
    row.index = s.index;
    row.t = s.t;
    row.time_unix = clock.at(s.t);
    row.lon = p.lon;
    row.lat = p.lat;
    row.alt = s.altitude_m;
    row.length_m = s.length_m;
    row.frequency_hz = s.frequency_hz;
    row.azimuth_deg = s.azimuth_deg;
    row.azimuth_source = std::string(to_string(s.azimuth_source));
    row.motion = std::string(to_string(s.motion));
    row.vertical_mode = std::string(to_string(s.vertical_mode));
    row.altitude_datum = std::string(to_string(s.altitude_datum));
    row.disturbed = s.disturbed;
    row.sigma_e_m = p.sigma_e_m;
    row.sigma_n_m = p.sigma_n_m;
    row.rho_en = p.rho_en;
    row.altitude_m = s.altitude_m;
    row.floor = s.floor;
    rows.push_back(std::move(row));
  }
  return rows;
}

// The walk as one line (the start, then every placed step) with the summary's figures; a walk
// that is not georeferenced has no line.
db::TrajectoryRow trajectory_row(const engine::Reconstruction& r, const geo::Placement& placement,
                                 const std::vector<db::StepRow>& steps, engine::Mode mode,
                                 const UnixClock& clock) {
  db::TrajectoryRow tr;
  const double start_alt = r.steps.empty() ? 0.0 : r.steps.front().altitude_m;
  if (placement.georeferenced) {
    tr.coordinates.push_back({placement.start.lon, placement.start.lat, start_alt});
    for (const auto& s : steps) tr.coordinates.push_back({s.lon, s.lat, s.alt});
  }
  tr.steps = r.summary.steps;
  tr.distance_m = r.summary.distance_m;
  tr.duration_s = r.summary.duration_s;
  tr.start_unix = std::isfinite(r.summary.t_first) ? clock.at(r.summary.t_first) : std::nullopt;
  tr.end_unix = std::isfinite(r.summary.t_last) ? clock.at(r.summary.t_last) : std::nullopt;
  tr.mode = std::string(to_string(mode));
  return tr;
}

// Every GNSS fix the engine screened, with its verdict.
std::vector<db::FixRow> fix_rows(const std::vector<engine::ScreenedFix>& fixes,
                                 const UnixClock& clock) {
  std::vector<db::FixRow> rows;
  for (const engine::ScreenedFix& f : fixes) {
    db::FixRow row;
    row.t = f.fix.t;
    row.time_unix = clock.at(f.fix.t);
    row.lon = f.fix.lon;
    row.lat = f.fix.lat;
    row.alt = std::isfinite(f.fix.alt) ? f.fix.alt : 0.0;
    row.h_acc_m = f.fix.h_acc_m;
    row.accepted = f.accepted;
    row.reason = f.reason;
    row.innovation_m = finite_or_none(f.innovation_m);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<db::ControlPointRow> control_point_rows(
    const std::vector<engine::ControlPoint>& points) {
  std::vector<db::ControlPointRow> rows;
  for (const engine::ControlPoint& c : points) {
    db::ControlPointRow row;
    row.t = c.t;
    row.lon = c.lon;
    row.lat = c.lat;
    row.alt = finite_or_none(c.alt);
    row.sigma_m = c.sigma_m;
    row.floor = c.floor;
    row.name = c.name;
    rows.push_back(std::move(row));
  }
  return rows;
}

// How far the walk can be trusted: disturbance, GNSS, control points, the issues found, the
// final position's σ.
json quality_of(const engine::Reconstruction& r, const geo::Placement& placement,
                const std::string& field_note) {
  json notes = json::array();
  if (!field_note.empty()) notes.push_back(field_note);
  json issues = json::array();
  for (const auto& i : r.summary.issues)
    issues.push_back({{"severity", i.severity == engine::Severity::error ? "error" : "warning"},
                      {"stream", i.stream},
                      {"kind", i.kind},
                      {"message", describe(i)}});
  json quality = {{"disturbed_steps", r.summary.disturbed_steps},
                  {"fixes_seen", r.summary.fixes},
                  {"fixes_accepted", r.summary.fixes_accepted},
                  {"control_points_used", r.summary.control_points_used},
                  {"georeferenced", placement.georeferenced},
                  {"issues", issues},
                  {"notes", notes}};
  if (!placement.steps.empty()) {
    const auto& last = placement.steps.back();
    quality["final_sigma_m"] =
        std::sqrt(last.sigma_e_m * last.sigma_e_m + last.sigma_n_m * last.sigma_n_m);
  }
  return quality;
}

}  // namespace

db::SessionResult result_rows(const engine::Session& session, const engine::Reconstruction& r,
                              const geo::Placement& placement, engine::Mode mode,
                              const std::string& field_note) {
  db::SessionResult out;
  api::TrajectoryInfo info{&session, &r.summary, &r.steps, &placement, mode, &r.fixes};
  out.geojson = api::write_trajectory_geojson(info);

  const UnixClock clock{session.t0_unix};
  out.steps = step_rows(r.steps, placement, clock);
  out.trajectory = trajectory_row(r, placement, out.steps, mode, clock);
  out.fixes = fix_rows(r.fixes, clock);
  out.control_points = control_point_rows(session.control_points);

  // The session summary is the trajectory's own properties (the fixes live in gnss_fixes).
  info.fixes = nullptr;
  json summary = json::parse(api::write_trajectory_summary(info));
  const json quality = quality_of(r, placement, field_note);
  summary["quality"] = quality;
  out.trajectory.quality_json = quality.dump();
  out.summary_json = summary.dump();
  return out;
}

}  // namespace traverse::server
