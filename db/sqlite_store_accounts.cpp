// The SQLite store: subjects, devices and API tokens.
#include "db/gpkg_contents.hpp"
#include "db/iso_time.hpp"
#include "db/random_id.hpp"
#include "db/sqlite_store.hpp"

namespace traverse::db {

std::optional<SubjectRecord> SqliteStore::subject(const std::string& id) const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c,
                       "SELECT id, height_m, leg_length_m, step_a_m, step_b_m_per_hz, "
                       "sessions_learnt, updated_at FROM subjects WHERE id = ?");
  st.bind(id);
  if (!st.step()) return std::nullopt;
  SubjectRecord s;
  s.id = st.text(0);
  s.height_m = st.optional_real(1);
  s.leg_length_m = st.optional_real(2);
  s.step_a_m = st.optional_real(3);
  s.step_b_m_per_hz = st.optional_real(4);
  s.sessions_learnt = static_cast<int>(st.integer(5));
  s.updated_at = st.text(6);
  return s;
}

void SqliteStore::put_subject(const SubjectRecord& s) {
  if (s.id.empty()) throw StoreError("a subject needs an id");
  Write tx(*this);
  write_subject(s);
  tx.commit();
}

void SqliteStore::write_subject(const SubjectRecord& s) {
  if (s.id.empty()) throw StoreError("a subject needs an id");
  sqlite::Statement st(
      writer_,
      "INSERT INTO subjects (id, height_m, leg_length_m, step_a_m, "
      "step_b_m_per_hz, sessions_learnt, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?) "
      "ON CONFLICT (id) DO UPDATE SET height_m = excluded.height_m, "
      "leg_length_m = excluded.leg_length_m, step_a_m = excluded.step_a_m, "
      "step_b_m_per_hz = excluded.step_b_m_per_hz, "
      "sessions_learnt = excluded.sessions_learnt, updated_at = excluded.updated_at");
  st.bind(s.id).bind(s.height_m).bind(s.leg_length_m).bind(s.step_a_m).bind(s.step_b_m_per_hz);
  st.bind(s.sessions_learnt).bind(now_iso()).run();
  touch_contents(writer_, "subjects");
}

void SqliteStore::touch_device(const DeviceRecord& d) {
  if (d.id.empty()) throw StoreError("a device needs an id");
  Write tx(*this);
  // What an upload does not say (empty fields, an empty calibration) keeps what was known.
  sqlite::Statement st(
      writer_,
      "INSERT INTO devices (id, model, placement, forward_axis, calibration, last_seen) "
      "VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT (id) DO UPDATE SET "
      "model = COALESCE(NULLIF(excluded.model, ''), model), "
      "placement = COALESCE(NULLIF(excluded.placement, ''), placement), "
      "forward_axis = COALESCE(NULLIF(excluded.forward_axis, ''), forward_axis), "
      "calibration = CASE WHEN excluded.calibration IN ('', '{}') THEN calibration "
      "ELSE excluded.calibration END, last_seen = excluded.last_seen");
  st.bind(d.id).bind(d.model).bind(d.placement).bind(d.forward_axis);
  st.bind(d.calibration_json.empty() ? "{}" : d.calibration_json).bind(now_iso()).run();
  touch_contents(writer_, "devices");
  tx.commit();
}

std::optional<DeviceRecord> SqliteStore::device(const std::string& id) const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c,
                       "SELECT id, model, placement, forward_axis, calibration, last_seen "
                       "FROM devices WHERE id = ?");
  st.bind(id);
  if (!st.step()) return std::nullopt;
  return DeviceRecord{st.text(0), st.text(1), st.text(2), st.text(3), st.text(4), st.text(5)};
}

namespace {

constexpr const char* kTokenColumns = "id, name, role, created_at, revoked";

TokenRecord read_token(const sqlite::Statement& st) {
  TokenRecord t;
  t.id = st.text(0);
  t.name = st.text(1);
  t.role = role_from(st.text(2)).value_or(Role::reader);
  t.created_at = st.text(3);
  t.revoked = st.integer(4) != 0;
  return t;
}

}  // namespace

TokenRecord SqliteStore::create_token(const std::string& token, const std::string& name,
                                      Role role) {
  if (token.empty()) throw StoreError("a token cannot be empty");
  if (name.empty()) throw StoreError("a token needs a name");
  const auto hash = sha256_hex(token);
  Write tx(*this);
  {
    sqlite::Statement st(writer_,
                         "SELECT name = ?, sha256 = ? FROM tokens WHERE name = ? OR sha256 = ?");
    st.bind(name).bind(hash).bind(name).bind(hash);
    if (st.step()) {
      if (st.integer(0)) throw StoreError("a token named '" + name + "' already exists");
      throw StoreError("this token is already registered");
    }
  }
  TokenRecord t;
  t.id = random_hex(12);
  t.name = name;
  t.role = role;
  t.created_at = now_iso();
  sqlite::Statement ins(writer_,
                        "INSERT INTO tokens (id, name, role, sha256, created_at, revoked) "
                        "VALUES (?, ?, ?, ?, ?, 0)");
  ins.bind(t.id).bind(t.name).bind(to_string(t.role)).bind(hash).bind(t.created_at).run();
  touch_contents(writer_, "tokens");
  tx.commit();
  return t;
}

std::optional<TokenRecord> SqliteStore::find_token(const std::string& token) const {
  if (token.empty()) return std::nullopt;
  auto c = readers_.acquire();
  sqlite::Statement st(
      *c, std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE sha256 = ? AND revoked = 0");
  st.bind(sha256_hex(token));
  if (!st.step()) return std::nullopt;
  return read_token(st);
}

std::vector<TokenRecord> SqliteStore::tokens() const {
  auto c = readers_.acquire();
  sqlite::Statement st(
      *c, std::string("SELECT ") + kTokenColumns + " FROM tokens ORDER BY created_at, name");
  std::vector<TokenRecord> out;
  while (st.step()) out.push_back(read_token(st));
  return out;
}

bool SqliteStore::revoke_token(const std::string& id_or_name) {
  Write tx(*this);
  // True when the token exists, revoked now or before (revoking twice is not an error).
  sqlite::Statement st(writer_, "UPDATE tokens SET revoked = 1 WHERE id = ?1 OR name = ?1");
  st.bind(id_or_name).run();
  const bool found = writer_.changes() > 0;
  if (found) touch_contents(writer_, "tokens");
  tx.commit();
  return found;
}

int SqliteStore::count_tokens(Role role) const {
  auto c = readers_.acquire();
  sqlite::Statement st(*c, "SELECT count(*) FROM tokens WHERE role = ? AND revoked = 0");
  st.bind(to_string(role));
  st.step();
  return static_cast<int>(st.integer(0));
}

}  // namespace traverse::db
