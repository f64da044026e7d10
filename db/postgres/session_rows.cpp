#include "db/postgres/session_rows.hpp"

namespace traverse::db::pg {

const char* const kSessionColumns =
    "id, client_id, format, device_id, subject_id, raw_sha256, raw_bytes, status, error, "
    "traverse_iso(created_at), traverse_iso(updated_at), start_unix, end_unix, distance_m, "
    "duration_s, steps, min_lon, min_lat, max_lon, max_lat, summary, params, token_id";

SessionRecord read_session(const Result& r, int row) {
  SessionRecord s;
  s.id = r.text(row, 0);
  s.client_id = r.text(row, 1);
  s.format = r.text(row, 2);
  s.device_id = r.text(row, 3);
  s.subject_id = r.text(row, 4);
  s.raw = {r.text(row, 5), r.integer(row, 6)};
  s.status = session_status_from(r.view(row, 7)).value_or(SessionStatus::failed);
  s.error = r.text(row, 8);
  s.created_at = r.text(row, 9);
  s.updated_at = r.text(row, 10);
  s.start_unix = r.optional_real(row, 11);
  s.end_unix = r.optional_real(row, 12);
  s.distance_m = r.real(row, 13);
  s.duration_s = r.real(row, 14);
  s.steps = static_cast<int>(r.integer(row, 15));
  if (!r.is_null(row, 16) && !r.is_null(row, 17) && !r.is_null(row, 18) && !r.is_null(row, 19))
    s.bbox =
        std::array<double, 4>{r.real(row, 16), r.real(row, 17), r.real(row, 18), r.real(row, 19)};
  s.summary_json = r.text(row, 20);
  s.params_json = r.text(row, 21);
  s.token_id = r.text(row, 22);
  return s;
}

std::optional<SessionRecord> find_session(Connection& c, const std::string& id) {
  const auto r = c.exec(std::string("SELECT ") + kSessionColumns + " FROM sessions WHERE id = $1",
                        Params().add(id));
  if (!r.rows()) return std::nullopt;
  return read_session(r, 0);
}

}  // namespace traverse::db::pg
