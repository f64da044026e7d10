#include "db/session_rows.hpp"

namespace traverse::db {

const char* const kSessionColumns =
    "id, client_id, format, device_id, subject_id, raw_sha256, raw_bytes, status, error, "
    "created_at, updated_at, start_unix, end_unix, distance_m, duration_s, steps, "
    "min_lon, min_lat, max_lon, max_lat, summary, params, token_id";

SessionRecord read_session(const sqlite::Statement& st) {
  SessionRecord s;
  s.id = st.text(0);
  s.client_id = st.text(1);
  s.format = st.text(2);
  s.device_id = st.text(3);
  s.subject_id = st.text(4);
  s.raw = {st.text(5), st.integer(6)};
  s.status = session_status_from(st.text(7)).value_or(SessionStatus::failed);
  s.error = st.text(8);
  s.created_at = st.text(9);
  s.updated_at = st.text(10);
  s.start_unix = st.optional_real(11);
  s.end_unix = st.optional_real(12);
  s.distance_m = st.real(13);
  s.duration_s = st.real(14);
  s.steps = static_cast<int>(st.integer(15));
  if (!st.is_null(16) && !st.is_null(17) && !st.is_null(18) && !st.is_null(19))
    s.bbox = std::array<double, 4>{st.real(16), st.real(17), st.real(18), st.real(19)};
  s.summary_json = st.text(20);
  s.params_json = st.text(21);
  s.token_id = st.text(22);
  return s;
}

std::optional<SessionRecord> find_session(sqlite::Connection& c, const std::string& id) {
  sqlite::Statement st(c, std::string("SELECT ") + kSessionColumns + " FROM sessions WHERE id = ?");
  st.bind(id);
  if (!st.step()) return std::nullopt;
  return read_session(st);
}

}  // namespace traverse::db
