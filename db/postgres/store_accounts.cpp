// The PostgreSQL store: subjects, devices and API tokens.
#include "db/postgres/schema.hpp"
#include "db/postgres/store.hpp"
#include "db/random_id.hpp"
#include "db/sha256.hpp"

namespace traverse::db {
namespace {

using pg::Params;

constexpr const char* kTokenColumns = "id, name, role, traverse_iso(created_at), revoked";

TokenRecord read_token(const pg::Result& r, int row) {
  TokenRecord t;
  t.id = r.text(row, 0);
  t.name = r.text(row, 1);
  t.role = role_from(r.view(row, 2)).value_or(Role::reader);
  t.created_at = r.text(row, 3);
  t.revoked = r.boolean(row, 4);
  return t;
}

}  // namespace

std::optional<SubjectRecord> PgStore::subject(const std::string& id) const {
  auto c = pool_.acquire();
  const auto r = c->exec(
      "SELECT id, height_m, leg_length_m, step_a_m, step_b_m_per_hz, sessions_learnt, "
      "COALESCE(traverse_iso(updated_at), '') FROM subjects WHERE id = $1",
      Params().add(id));
  if (!r.rows()) return std::nullopt;
  SubjectRecord s;
  s.id = r.text(0, 0);
  s.height_m = r.optional_real(0, 1);
  s.leg_length_m = r.optional_real(0, 2);
  s.step_a_m = r.optional_real(0, 3);
  s.step_b_m_per_hz = r.optional_real(0, 4);
  s.sessions_learnt = static_cast<int>(r.integer(0, 5));
  s.updated_at = r.text(0, 6);
  return s;
}

void PgStore::put_subject(const SubjectRecord& s) {
  if (s.id.empty()) throw StoreError("a subject needs an id");
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  write_subject(*c, s);
  pg::bump_generation(*c);
  tx.commit();
}

void PgStore::write_subject(pg::Connection& c, const SubjectRecord& s) {
  if (s.id.empty()) throw StoreError("a subject needs an id");
  c.exec(
      "INSERT INTO subjects (id, height_m, leg_length_m, step_a_m, step_b_m_per_hz, "
      "sessions_learnt, updated_at) VALUES ($1, $2::float8, $3::float8, $4::float8, $5::float8, "
      "$6, date_trunc('milliseconds', now())) ON CONFLICT (id) DO UPDATE SET "
      "height_m = excluded.height_m, leg_length_m = excluded.leg_length_m, "
      "step_a_m = excluded.step_a_m, step_b_m_per_hz = excluded.step_b_m_per_hz, "
      "sessions_learnt = excluded.sessions_learnt, updated_at = excluded.updated_at",
      Params()
          .add(s.id)
          .add(s.height_m)
          .add(s.leg_length_m)
          .add(s.step_a_m)
          .add(s.step_b_m_per_hz)
          .add(s.sessions_learnt));
}

void PgStore::touch_device(const DeviceRecord& d) {
  if (d.id.empty()) throw StoreError("a device needs an id");
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  // What an upload does not say (empty fields, an empty calibration) keeps what was known.
  c->exec(
      "INSERT INTO devices (id, model, placement, forward_axis, calibration, last_seen) "
      "VALUES ($1, $2, $3, $4, $5, date_trunc('milliseconds', now())) ON CONFLICT (id) DO UPDATE "
      "SET model = COALESCE(NULLIF(excluded.model, ''), devices.model), "
      "placement = COALESCE(NULLIF(excluded.placement, ''), devices.placement), "
      "forward_axis = COALESCE(NULLIF(excluded.forward_axis, ''), devices.forward_axis), "
      "calibration = CASE WHEN excluded.calibration IN ('', '{}') THEN devices.calibration "
      "ELSE excluded.calibration END, last_seen = excluded.last_seen",
      Params()
          .add(d.id)
          .add(d.model)
          .add(d.placement)
          .add(d.forward_axis)
          .add(d.calibration_json.empty() ? "{}" : d.calibration_json));
  pg::bump_generation(*c);
  tx.commit();
}

std::optional<DeviceRecord> PgStore::device(const std::string& id) const {
  auto c = pool_.acquire();
  const auto r = c->exec(
      "SELECT id, model, placement, forward_axis, calibration, "
      "COALESCE(traverse_iso(last_seen), '') FROM devices WHERE id = $1",
      Params().add(id));
  if (!r.rows()) return std::nullopt;
  return DeviceRecord{r.text(0, 0), r.text(0, 1), r.text(0, 2),
                      r.text(0, 3), r.text(0, 4), r.text(0, 5)};
}

TokenRecord PgStore::create_token(const std::string& token, const std::string& name, Role role) {
  if (token.empty()) throw StoreError("a token cannot be empty");
  if (name.empty()) throw StoreError("a token needs a name");
  const auto hash = sha256_hex(token);
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  auto refuse_existing = [&] {
    const auto r =
        c->exec("SELECT name = $1, sha256 = $2 FROM tokens WHERE name = $1 OR sha256 = $2 LIMIT 1",
                Params().add(name).add(hash));
    if (!r.rows()) return;
    if (r.boolean(0, 0)) throw StoreError("a token named '" + name + "' already exists");
    throw StoreError("this token is already registered");
  };
  refuse_existing();
  TokenRecord t;
  t.id = random_hex(12);
  t.name = name;
  t.role = role;
  try {
    const auto r = c->exec(
        "INSERT INTO tokens (id, name, role, sha256, created_at, revoked) VALUES ($1, $2, $3, $4, "
        "date_trunc('milliseconds', now()), false) RETURNING traverse_iso(created_at)",
        Params().add(t.id).add(t.name).add(to_string(t.role)).add(hash));
    t.created_at = r.text(0, 0);
    pg::bump_generation(*c);
    tx.commit();
  } catch (const pg::Error& e) {
    if (e.sqlstate != "23505") throw;
    // Another instance created the same name or token meanwhile: say which, as above, once
    // the failed transaction is ended (an aborted one answers nothing).
    tx.rollback();
    refuse_existing();
    throw;
  }
  return t;
}

std::optional<TokenRecord> PgStore::find_token(const std::string& token) const {
  if (token.empty()) return std::nullopt;
  auto c = pool_.acquire();
  const auto r = c->exec(
      std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE sha256 = $1 AND NOT revoked",
      Params().add(sha256_hex(token)));
  if (!r.rows()) return std::nullopt;
  return read_token(r, 0);
}

std::vector<TokenRecord> PgStore::tokens() const {
  auto c = pool_.acquire();
  const auto r =
      c->exec(std::string("SELECT ") + kTokenColumns + " FROM tokens ORDER BY created_at, name");
  std::vector<TokenRecord> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(read_token(r, i));
  return out;
}

bool PgStore::revoke_token(const std::string& id_or_name) {
  auto c = pool_.acquire();
  pg::Transaction tx(*c);
  // True when the token exists, revoked now or before (revoking twice is not an error).
  const auto r = c->exec("UPDATE tokens SET revoked = true WHERE id = $1 OR name = $1",
                         Params().add(id_or_name));
  const bool found = r.affected() > 0;
  if (found) pg::bump_generation(*c);
  tx.commit();
  return found;
}

int PgStore::count_tokens(Role role) const {
  auto c = pool_.acquire();
  const auto r = c->exec("SELECT count(*) FROM tokens WHERE role = $1 AND NOT revoked",
                         Params().add(to_string(role)));
  return static_cast<int>(r.integer(0, 0));
}

}  // namespace traverse::db
