#include "db/migrations.hpp"

#include "db/geopackage_schema.hpp"

namespace traverse::db {
namespace {

// The four feature tables: what a reconstruction places on the map.
std::string feature_tables_sql() {
  std::string s = feature_table_sql({"steps", "POINT", true, R"(
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  "index" INTEGER NOT NULL,
  t REAL NOT NULL,
  time DATETIME,
  length_m REAL,
  frequency_hz REAL,
  azimuth_deg REAL,
  azimuth_source TEXT,
  motion TEXT,
  disturbed BOOLEAN,
  sigma_e_m REAL,
  sigma_n_m REAL,
  rho_en REAL,
  altitude_m REAL,
  vertical_mode TEXT,
  floor INTEGER)",
                                     "One point per step of a reconstructed walk (altitude as Z)"});
  s += "CREATE INDEX steps_session ON steps(session_id, \"index\");\n";

  s += feature_table_sql({"trajectories", "LINESTRING", true, R"(
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  device_id TEXT,
  subject_id TEXT,
  start_time DATETIME,
  end_time DATETIME,
  distance_m REAL,
  steps INTEGER,
  duration_s REAL,
  mode TEXT,
  quality TEXT)",
                          "The whole walk of each session"});
  s += "CREATE INDEX trajectories_session ON trajectories(session_id);\n";

  s += feature_table_sql({"gnss_fixes", "POINT", false, R"(
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  t REAL NOT NULL,
  time DATETIME,
  h_acc_m REAL,
  accepted BOOLEAN,
  reason TEXT,
  innovation_m REAL,
  alt_m REAL)",
                          "GNSS fixes of each session with the screening verdict"});
  s += "CREATE INDEX gnss_fixes_session ON gnss_fixes(session_id, t);\n";

  s += feature_table_sql({"control_points", "POINT", false, R"(
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  t REAL NOT NULL,
  name TEXT,
  sigma_m REAL,
  floor INTEGER,
  alt REAL)",
                          "Known points passed during each session"});
  s += "CREATE INDEX control_points_session ON control_points(session_id, t);\n";
  return s;
}

// The catalogue: sessions and their documents. Attribute tables, here and below, carry an
// INTEGER PRIMARY KEY AUTOINCREMENT (GeoPackage requirement) and their own text keys as UNIQUE
// columns.
std::string session_tables_sql() {
  std::string s = attributes_table_sql("sessions", R"(
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  id TEXT NOT NULL UNIQUE,
  client_id TEXT NOT NULL DEFAULT '',
  format TEXT NOT NULL,
  device_id TEXT NOT NULL DEFAULT '',
  subject_id TEXT NOT NULL DEFAULT '',
  raw_sha256 TEXT NOT NULL,
  raw_bytes INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('live', 'queued', 'processing', 'done', 'failed')),
  error TEXT NOT NULL DEFAULT '',
  created_at DATETIME NOT NULL,
  updated_at DATETIME NOT NULL,
  start_time DATETIME,
  end_time DATETIME,
  start_unix REAL,
  end_unix REAL,
  distance_m REAL NOT NULL DEFAULT 0,
  duration_s REAL NOT NULL DEFAULT 0,
  steps INTEGER NOT NULL DEFAULT 0,
  min_lon REAL,
  min_lat REAL,
  max_lon REAL,
  max_lat REAL,
  summary TEXT NOT NULL DEFAULT '{}',
  params TEXT NOT NULL DEFAULT '{}',
  last_message_at DATETIME)",
                                       "Uploaded sessions: status, raw upload, summary");
  // The client's own id (for a push session: Sensor Logger's sessionId) is unique per device.
  s += "CREATE UNIQUE INDEX sessions_client_key ON sessions(device_id, client_id) "
       "WHERE client_id <> '';\n"
       "CREATE INDEX sessions_newest ON sessions(created_at, id);\n"
       "CREATE INDEX sessions_raw ON sessions(raw_sha256);\n"
       "CREATE INDEX sessions_status ON sessions(status);\n";

  // Large documents live apart so that listing sessions never reads them.
  s += R"(CREATE TABLE session_documents (
  session_id TEXT NOT NULL PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  trajectory_geojson TEXT NOT NULL
);
)";
  return s;
}

std::string job_queue_sql() {
  return attributes_table_sql("jobs", R"(
  id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  kind TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('queued', 'processing', 'done', 'failed')),
  attempts INTEGER NOT NULL DEFAULT 0,
  error TEXT NOT NULL DEFAULT '',
  created_at DATETIME NOT NULL,
  started_at DATETIME,
  finished_at DATETIME)",
                              "Reconstruction job queue") +
         "CREATE INDEX jobs_queue ON jobs(status, id);\n"
         "CREATE INDEX jobs_session ON jobs(session_id);\n";
}

// The raw store's index of the push messages a live session was sent.
std::string push_messages_sql() {
  return attributes_table_sql("push_messages", R"(
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  session_id TEXT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  message_id INTEGER NOT NULL,
  raw_sha256 TEXT NOT NULL,
  raw_bytes INTEGER NOT NULL,
  received_at DATETIME NOT NULL,
  UNIQUE (session_id, message_id))",
                              "Sensor Logger push messages, each kept raw") +
         "CREATE INDEX push_messages_raw ON push_messages(raw_sha256);\n";
}

// The accounts: devices, subjects (walkers) and API tokens.
std::string account_tables_sql() {
  std::string s = attributes_table_sql("devices", R"(
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  id TEXT NOT NULL UNIQUE,
  model TEXT NOT NULL DEFAULT '',
  placement TEXT NOT NULL DEFAULT '',
  forward_axis TEXT NOT NULL DEFAULT '',
  calibration TEXT NOT NULL DEFAULT '{}',
  last_seen DATETIME)",
                                       "Recording devices");

  s += attributes_table_sql("subjects", R"(
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  id TEXT NOT NULL UNIQUE,
  height_m REAL,
  leg_length_m REAL,
  step_a_m REAL,
  step_b_m_per_hz REAL,
  sessions_learnt INTEGER NOT NULL DEFAULT 0,
  updated_at DATETIME)",
                            "Walkers and their learnt step model");

  s += attributes_table_sql("tokens", R"(
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL UNIQUE,
  role TEXT NOT NULL CHECK (role IN ('device', 'reader', 'admin')),
  sha256 TEXT NOT NULL UNIQUE,
  created_at DATETIME NOT NULL,
  revoked BOOLEAN NOT NULL DEFAULT 0)",
                            "API tokens (only their SHA-256 is kept)");
  return s;
}

// Version 1: the GeoPackage, the four feature tables and the catalogue.
std::string initial_schema() {
  return gpkg_core_sql() + feature_tables_sql() + session_tables_sql() + job_queue_sql() +
         push_messages_sql() + account_tables_sql();
}

}  // namespace

const std::vector<std::string>& schema_migrations() {
  static const std::vector<std::string> steps = {
      initial_schema(),
      // 2: time filters (WFS During, OAPIF datetime) and time-sorted pages use an index.
      "CREATE INDEX IF NOT EXISTS steps_time ON steps(time);"
      "CREATE INDEX IF NOT EXISTS gnss_fixes_time ON gnss_fixes(time);"
      "CREATE INDEX IF NOT EXISTS trajectories_start_time ON trajectories(start_time);",
      // 3: a session remembers the device token that uploaded or pushed it, and the client's
      // id is unique per token and device: another device's token reusing it (or the same
      // bytes) makes a session of its own instead of reaching the first one's.
      "ALTER TABLE sessions ADD COLUMN token_id TEXT NOT NULL DEFAULT '';"
      "DROP INDEX sessions_client_key;"
      "CREATE UNIQUE INDEX sessions_client_key ON sessions(token_id, device_id, client_id) "
      "WHERE client_id <> '';",
      // 4: a step says which datum its altitude is in (engine/altitude_datum.hpp): `start` until
      // a known height, `ellipsoid` after. Steps stored before it have none (NULL): they were
      // either, and nothing kept says which.
      "ALTER TABLE steps ADD COLUMN altitude_datum TEXT;",
  };
  return steps;
}

int schema_version(sqlite::Connection& c) {
  sqlite::Statement exists(
      c, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'traverse_schema'");
  if (!exists.step()) return 0;
  sqlite::Statement v(c, "SELECT max(version) FROM traverse_schema");
  return v.step() && !v.is_null(0) ? static_cast<int>(v.integer(0)) : 0;
}

int apply_migrations(sqlite::Connection& c) {
  const auto& steps = schema_migrations();
  const int known = static_cast<int>(steps.size());
  for (;;) {
    // Re-read inside the write lock: another process may be migrating the same file.
    sqlite::WriteTransaction tx(c);
    const int version = schema_version(c);
    if (version > known)
      throw StoreError("the database is at schema version " + std::to_string(version) +
                       ", newer than this program knows (" + std::to_string(known) +
                       "): upgrade traverse before opening it");
    if (version == known) {
      tx.commit();
      return version;
    }
    try {
      c.exec(steps[static_cast<std::size_t>(version)]);
      c.exec(
          "CREATE TABLE IF NOT EXISTS traverse_schema (version INTEGER NOT NULL);"
          "DELETE FROM traverse_schema;");
      sqlite::Statement record(c, "INSERT INTO traverse_schema (version) VALUES (?)");
      record.bind(version + 1).run();
    } catch (const StoreError& e) {
      throw StoreError("schema migration " + std::to_string(version + 1) + " failed: " + e.what());
    }
    tx.commit();
  }
}

}  // namespace traverse::db
