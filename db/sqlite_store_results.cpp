// The SQLite store: writing a reconstruction's features (finished or live partial results).
#include <algorithm>

#include "db/geopackage_schema.hpp"
#include "db/gpkg_contents.hpp"
#include "db/gpkg_geometry.hpp"
#include "db/iso_time.hpp"
#include "db/sqlite_store.hpp"

namespace traverse::db {
namespace {

std::optional<std::string> iso_or_null(const std::optional<double>& unix_s) {
  if (!unix_s) return std::nullopt;
  return iso_utc(*unix_s);
}

struct Extents {
  Envelope steps, trajectories, fixes, control_points;
};

Extents insert_features(sqlite::Connection& c, const std::string& session_id,
                        const std::string& device_id, const std::string& subject_id,
                        const SessionResult& r) {
  Extents e;
  sqlite::Statement step(c,
                         "INSERT INTO steps (geom, session_id, \"index\", t, time, length_m, "
                         "frequency_hz, azimuth_deg, azimuth_source, motion, disturbed, sigma_e_m, "
                         "sigma_n_m, rho_en, altitude_m, vertical_mode, floor, altitude_datum) "
                         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& s : r.steps) {
    step.reset();
    step.bind_blob(gpkg_point_z(s.lon, s.lat, s.alt)).bind(session_id).bind(s.index).bind(s.t);
    step.bind(iso_or_null(s.time_unix)).bind(s.length_m).bind(s.frequency_hz).bind(s.azimuth_deg);
    step.bind(s.azimuth_source).bind(s.motion).bind(s.disturbed).bind(s.sigma_e_m);
    step.bind(s.sigma_n_m).bind(s.rho_en).bind(s.altitude_m).bind(s.vertical_mode).bind(s.floor);
    step.bind(s.altitude_datum);
    step.run();
    e.steps.add(s.lon, s.lat);
  }

  const auto& t = r.trajectory;
  sqlite::Statement traj(c,
                         "INSERT INTO trajectories (geom, session_id, device_id, subject_id, "
                         "start_time, end_time, distance_m, steps, duration_s, mode, quality) "
                         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  // A line needs two points; a walk without steps keeps its row without a geometry.
  if (t.coordinates.size() >= 2)
    traj.bind_blob(gpkg_line_string_z(t.coordinates));
  else
    traj.bind(nullptr);
  traj.bind(session_id).bind(device_id).bind(subject_id).bind(iso_or_null(t.start_unix));
  traj.bind(iso_or_null(t.end_unix)).bind(t.distance_m).bind(t.steps).bind(t.duration_s);
  traj.bind(t.mode).bind(t.quality_json.empty() ? "{}" : t.quality_json).run();
  if (t.coordinates.size() >= 2)
    for (const auto& p : t.coordinates) e.trajectories.add(p[0], p[1]);

  sqlite::Statement fix(c,
                        "INSERT INTO gnss_fixes (geom, session_id, t, time, h_acc_m, accepted, "
                        "reason, innovation_m, alt_m) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& f : r.fixes) {
    fix.reset();
    fix.bind_blob(gpkg_point(f.lon, f.lat))
        .bind(session_id)
        .bind(f.t)
        .bind(iso_or_null(f.time_unix));
    fix.bind(f.h_acc_m).bind(f.accepted).bind(f.reason).bind(f.innovation_m).bind(f.alt).run();
    e.fixes.add(f.lon, f.lat);
  }

  sqlite::Statement cp(
      c,
      "INSERT INTO control_points (geom, session_id, t, name, sigma_m, floor, alt) "
      "VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (const auto& p : r.control_points) {
    cp.reset();
    cp.bind_blob(gpkg_point(p.lon, p.lat)).bind(session_id).bind(p.t).bind(p.name);
    cp.bind(p.sigma_m).bind(p.floor).bind(p.alt).run();
    e.control_points.add(p.lon, p.lat);
  }
  return e;
}

}  // namespace

void SqliteStore::write_result(const std::string& session_id, const SessionResult& r) {
  std::string device_id, subject_id, status;
  {
    sqlite::Statement st(writer_,
                         "SELECT device_id, subject_id, status FROM sessions WHERE id = ?");
    st.bind(session_id);
    if (!st.step()) throw StoreError("no session " + session_id + " to store a result for");
    device_id = st.text(0), subject_id = st.text(1), status = st.text(2);
  }
  // An earlier result goes first. A finished result shrinks the extents back to what remains; a
  // live partial (rewritten for every message) only widens them, which stays cheap.
  const bool partial = status == "live";
  std::vector<std::string_view> replaced;
  for (const auto table : kFeatureTables) {
    sqlite::Statement del(writer_, "DELETE FROM " + std::string(table) + " WHERE session_id = ?");
    del.bind(session_id).run();
    if (writer_.changes() > 0) replaced.push_back(table);
  }
  const auto e = insert_features(writer_, session_id, device_id, subject_id, r);
  const std::pair<std::string_view, const Envelope*> extents[] = {
      {"steps", &e.steps},
      {"trajectories", &e.trajectories},
      {"gnss_fixes", &e.fixes},
      {"control_points", &e.control_points}};
  for (const auto& [table, env] : extents) {
    if (!partial && std::find(replaced.begin(), replaced.end(), table) != replaced.end())
      recompute_contents_extent(writer_, table);
    else
      widen_contents_extent(writer_, table, *env);
  }

  Envelope bbox = e.steps;
  bbox.add(e.trajectories);
  const auto& t = r.trajectory;
  sqlite::Statement up(writer_,
                       "UPDATE sessions SET summary = ?, start_time = ?, end_time = ?, "
                       "start_unix = ?, end_unix = ?, distance_m = ?, duration_s = ?, steps = ?, "
                       "min_lon = ?, min_lat = ?, max_lon = ?, max_lat = ? WHERE id = ?");
  up.bind(r.summary_json.empty() ? "{}" : r.summary_json).bind(iso_or_null(t.start_unix));
  up.bind(iso_or_null(t.end_unix)).bind(t.start_unix).bind(t.end_unix).bind(t.distance_m);
  up.bind(t.duration_s).bind(t.steps != 0 ? t.steps : static_cast<int>(r.steps.size()));
  if (bbox.empty())
    up.bind(nullptr).bind(nullptr).bind(nullptr).bind(nullptr);
  else
    up.bind(bbox.min_x).bind(bbox.min_y).bind(bbox.max_x).bind(bbox.max_y);
  up.bind(session_id).run();

  if (r.geojson.empty()) {
    sqlite::Statement del(writer_, "DELETE FROM session_documents WHERE session_id = ?");
    del.bind(session_id).run();
  } else {
    sqlite::Statement doc(writer_,
                          "INSERT INTO session_documents (session_id, trajectory_geojson) "
                          "VALUES (?, ?) ON CONFLICT (session_id) DO UPDATE SET "
                          "trajectory_geojson = excluded.trajectory_geojson");
    doc.bind(session_id).bind(r.geojson).run();
  }
  touch_contents(writer_, "sessions");
}

void SqliteStore::store_partial(const std::string& session_id, const SessionResult& partial) {
  Write tx(*this);
  write_result(session_id, partial);
  tx.commit();
}

}  // namespace traverse::db
