// The PostgreSQL store: writing a reconstruction's features (finished or live partial results).
// Rows go in multi-row INSERTs (one round trip per few hundred rows, not per row), geometries as
// WKB parameters.
#include <functional>

#include "db/gpkg_geometry.hpp"
#include "db/iso_time.hpp"
#include "db/postgres/store.hpp"
#include "db/postgres/wkb.hpp"

namespace traverse::db {
namespace {

using pg::Params;

std::optional<std::string> iso_or_null(const std::optional<double>& unix_s) {
  if (!unix_s) return std::nullopt;
  return iso_utc(*unix_s);
}

// INSERT INTO `head` VALUES (…), (…): `row(i, p)` adds row i's values to p and returns its
// tuple. Rows at most kRowsPerInsert to a statement (PostgreSQL takes 65,535 parameters).
constexpr std::size_t kRowsPerInsert = 500;
void insert_rows(pg::Connection& c, const std::string& head, std::size_t n,
                 const std::function<std::string(std::size_t, Params&)>& row) {
  for (std::size_t first = 0; first < n; first += kRowsPerInsert) {
    Params p;
    std::string sql = head + " VALUES ";
    for (std::size_t i = first; i < std::min(n, first + kRowsPerInsert); ++i)
      sql += (i > first ? ", " : "") + row(i, p);
    c.exec(sql, p);
  }
}

std::string geometry(Params& p, const std::string& wkb) {
  return "ST_GeomFromWKB(" + p.put_bytes(wkb) + ", 4326)";
}

void insert_steps(pg::Connection& c, const std::string& session_id, const SessionResult& r) {
  insert_rows(c,
              "INSERT INTO steps (geom, session_id, \"index\", t, time, length_m, frequency_hz, "
              "azimuth_deg, azimuth_source, motion, disturbed, sigma_e_m, sigma_n_m, rho_en, "
              "altitude_m, vertical_mode, floor, altitude_datum)",
              r.steps.size(), [&](std::size_t i, Params& p) {
                const auto& s = r.steps[i];
                std::string t = "(" + geometry(p, pg::wkb_point_z(s.lon, s.lat, s.alt));
                t += ", " + p.put(session_id) + ", " + p.put(s.index) + ", " + p.put(s.t);
                t += ", " + p.put(iso_or_null(s.time_unix)) + "::timestamptz";
                t += ", " + p.put(s.length_m) + ", " + p.put(s.frequency_hz);
                t += ", " + p.put(s.azimuth_deg) + ", " + p.put(s.azimuth_source);
                t += ", " + p.put(s.motion) + ", " + p.put(s.disturbed) + "::boolean";
                t += ", " + p.put(s.sigma_e_m) + ", " + p.put(s.sigma_n_m);
                t += ", " + p.put(s.rho_en) + ", " + p.put(s.altitude_m);
                t += ", " + p.put(s.vertical_mode) + ", " + p.put(s.floor) + "::integer";
                return t + ", " + p.put(s.altitude_datum) + ")";
              });
}

void insert_trajectory(pg::Connection& c, const std::string& session_id,
                       const std::string& device_id, const std::string& subject_id,
                       const TrajectoryRow& t) {
  Params p;
  // A line needs two points; a walk without steps keeps its row without a geometry.
  const std::string geom =
      t.coordinates.size() >= 2 ? geometry(p, pg::wkb_line_string_z(t.coordinates)) : "NULL";
  std::string sql =
      "INSERT INTO trajectories (geom, session_id, device_id, subject_id, start_time, end_time, "
      "distance_m, steps, duration_s, mode, quality) VALUES (" +
      geom;
  sql += ", " + p.put(session_id) + ", " + p.put(device_id) + ", " + p.put(subject_id);
  sql += ", " + p.put(iso_or_null(t.start_unix)) + "::timestamptz";
  sql += ", " + p.put(iso_or_null(t.end_unix)) + "::timestamptz";
  sql += ", " + p.put(t.distance_m) + ", " + p.put(t.steps) + ", " + p.put(t.duration_s);
  sql += ", " + p.put(t.mode) + ", " + p.put(t.quality_json.empty() ? "{}" : t.quality_json) + ")";
  c.exec(sql, p);
}

void insert_fixes_and_points(pg::Connection& c, const std::string& session_id,
                             const SessionResult& r) {
  insert_rows(c,
              "INSERT INTO gnss_fixes (geom, session_id, t, time, h_acc_m, accepted, reason, "
              "innovation_m, alt_m)",
              r.fixes.size(), [&](std::size_t i, Params& p) {
                const auto& f = r.fixes[i];
                std::string t = "(" + geometry(p, pg::wkb_point(f.lon, f.lat));
                t += ", " + p.put(session_id) + ", " + p.put(f.t);
                t += ", " + p.put(iso_or_null(f.time_unix)) + "::timestamptz";
                t += ", " + p.put(f.h_acc_m) + ", " + p.put(f.accepted) + "::boolean";
                t += ", " + p.put(f.reason) + ", " + p.put(f.innovation_m) + "::float8";
                return t + ", " + p.put(f.alt) + ")";
              });
  insert_rows(c, "INSERT INTO control_points (geom, session_id, t, name, sigma_m, floor, alt)",
              r.control_points.size(), [&](std::size_t i, Params& p) {
                const auto& cp = r.control_points[i];
                std::string t = "(" + geometry(p, pg::wkb_point(cp.lon, cp.lat));
                t += ", " + p.put(session_id) + ", " + p.put(cp.t) + ", " + p.put(cp.name);
                t += ", " + p.put(cp.sigma_m) + ", " + p.put(cp.floor) + "::integer";
                return t + ", " + p.put(cp.alt) + "::float8)";
              });
}

// The session's extent in each layer (session_extents), from the rows just written.
void write_extents(pg::Connection& c, const std::string& session_id, const SessionResult& r,
                   Envelope& steps_and_line) {
  Envelope steps, line, fixes, points;
  for (const auto& s : r.steps) steps.add(s.lon, s.lat);
  if (r.trajectory.coordinates.size() >= 2)
    for (const auto& p : r.trajectory.coordinates) line.add(p[0], p[1]);
  for (const auto& f : r.fixes) fixes.add(f.lon, f.lat);
  for (const auto& p : r.control_points) points.add(p.lon, p.lat);
  const std::pair<const char*, const Envelope*> extents[] = {{"steps", &steps},
                                                             {"trajectories", &line},
                                                             {"gnss_fixes", &fixes},
                                                             {"control_points", &points}};
  for (const auto& [table, e] : extents) {
    if (e->empty()) continue;
    c.exec(
        "INSERT INTO session_extents (session_id, table_name, min_x, min_y, max_x, max_y) "
        "VALUES ($1, $2, $3, $4, $5, $6)",
        Params()
            .add(session_id)
            .add(table)
            .add(e->min_x)
            .add(e->min_y)
            .add(e->max_x)
            .add(e->max_y));
  }
  steps_and_line = steps;
  steps_and_line.add(line);
}

}  // namespace

void PgStore::write_result(pg::Connection& c, const std::string& session_id,
                           const SessionResult& r) {
  const auto s = c.exec("SELECT device_id, subject_id FROM sessions WHERE id = $1 FOR UPDATE",
                        Params().add(session_id));
  if (!s.rows()) throw StoreError("no session " + session_id + " to store a result for");
  for (const char* table :
       {"steps", "trajectories", "gnss_fixes", "control_points", "session_extents"})
    c.exec(std::string("DELETE FROM ") + table + " WHERE session_id = $1",
           Params().add(session_id));
  insert_steps(c, session_id, r);
  insert_trajectory(c, session_id, s.text(0, 0), s.text(0, 1), r.trajectory);
  insert_fixes_and_points(c, session_id, r);
  Envelope bbox;
  write_extents(c, session_id, r, bbox);

  const auto& t = r.trajectory;
  Params p;
  p.add(r.summary_json.empty() ? "{}" : r.summary_json)
      .add(iso_or_null(t.start_unix))
      .add(iso_or_null(t.end_unix))
      .add(t.start_unix)
      .add(t.end_unix)
      .add(t.distance_m)
      .add(t.duration_s)
      .add(t.steps != 0 ? t.steps : static_cast<int>(r.steps.size()));
  if (bbox.empty())
    p.add(nullptr).add(nullptr).add(nullptr).add(nullptr);
  else
    p.add(bbox.min_x).add(bbox.min_y).add(bbox.max_x).add(bbox.max_y);
  p.add(session_id);
  c.exec(
      "UPDATE sessions SET summary = $1, start_time = $2::timestamptz, end_time = "
      "$3::timestamptz, start_unix = $4::float8, end_unix = $5::float8, distance_m = $6, "
      "duration_s = $7, steps = $8, min_lon = $9::float8, min_lat = $10::float8, "
      "max_lon = $11::float8, max_lat = $12::float8 WHERE id = $13",
      p);

  if (r.geojson.empty()) {
    c.exec("DELETE FROM session_documents WHERE session_id = $1", Params().add(session_id));
  } else {
    c.exec(
        "INSERT INTO session_documents (session_id, trajectory_geojson) VALUES ($1, $2) "
        "ON CONFLICT (session_id) DO UPDATE SET trajectory_geojson = excluded.trajectory_geojson",
        Params().add(session_id).add(r.geojson));
  }
}

}  // namespace traverse::db
