#include "db/migrate_tables.hpp"

#include <charconv>

namespace traverse::db {

namespace {

using K = MigratedColumn::Kind;

// Every table a migration copies, in an order their foreign keys allow, with their columns.
const std::vector<MigratedTable> kTables = {
    {"sessions",
     {{"fid", K::integer},
      {"id"},
      {"client_id"},
      {"format"},
      {"device_id"},
      {"subject_id"},
      {"raw_sha256"},
      {"raw_bytes", K::integer},
      {"status"},
      {"error"},
      {"created_at", K::time},
      {"updated_at", K::time},
      {"start_time", K::time},
      {"end_time", K::time},
      {"start_unix", K::real},
      {"end_unix", K::real},
      {"distance_m", K::real},
      {"duration_s", K::real},
      {"steps", K::integer},
      {"min_lon", K::real},
      {"min_lat", K::real},
      {"max_lon", K::real},
      {"max_lat", K::real},
      {"summary"},
      {"params"},
      {"last_message_at", K::time},
      {"token_id"}}},
    {"session_documents", {{"session_id"}, {"trajectory_geojson", K::document}}, false, false},
    {"jobs",
     {{"id", K::integer},
      {"session_id"},
      {"kind"},
      {"status"},
      {"attempts", K::integer},
      {"error"},
      {"created_at", K::time},
      {"started_at", K::time},
      {"finished_at", K::time}}},
    {"push_messages",
     {{"fid", K::integer},
      {"session_id"},
      {"message_id", K::integer},
      {"raw_sha256"},
      {"raw_bytes", K::integer},
      {"received_at", K::time}}},
    {"devices",
     {{"fid", K::integer},
      {"id"},
      {"model"},
      {"placement"},
      {"forward_axis"},
      {"calibration"},
      {"last_seen", K::time}}},
    {"subjects",
     {{"fid", K::integer},
      {"id"},
      {"height_m", K::real},
      {"leg_length_m", K::real},
      {"step_a_m", K::real},
      {"step_b_m_per_hz", K::real},
      {"sessions_learnt", K::integer},
      {"updated_at", K::time}}},
    {"tokens",
     {{"fid", K::integer},
      {"id"},
      {"name"},
      {"role"},
      {"sha256"},
      {"created_at", K::time},
      {"revoked", K::boolean}}},
    {"steps",
     {{"fid", K::integer},
      {"geom", K::geometry},
      {"session_id"},
      {"index", K::integer},
      {"t", K::real},
      {"time", K::time},
      {"length_m", K::real},
      {"frequency_hz", K::real},
      {"azimuth_deg", K::real},
      {"azimuth_source"},
      {"motion"},
      {"disturbed", K::boolean},
      {"sigma_e_m", K::real},
      {"sigma_n_m", K::real},
      {"rho_en", K::real},
      {"altitude_m", K::real},
      {"vertical_mode"},
      {"floor", K::integer},
      {"altitude_datum"}},
     true},
    {"trajectories",
     {{"fid", K::integer},
      {"geom", K::geometry},
      {"session_id"},
      {"device_id"},
      {"subject_id"},
      {"start_time", K::time},
      {"end_time", K::time},
      {"distance_m", K::real},
      {"steps", K::integer},
      {"duration_s", K::real},
      {"mode"},
      {"quality"}},
     true},
    {"gnss_fixes",
     {{"fid", K::integer},
      {"geom", K::geometry},
      {"session_id"},
      {"t", K::real},
      {"time", K::time},
      {"h_acc_m", K::real},
      {"accepted", K::boolean},
      {"reason"},
      {"innovation_m", K::real},
      {"alt_m", K::real}},
     true},
    {"control_points",
     {{"fid", K::integer},
      {"geom", K::geometry},
      {"session_id"},
      {"t", K::real},
      {"name"},
      {"sigma_m", K::real},
      {"floor", K::integer},
      {"alt", K::real}},
     true},
};

}  // namespace

const std::vector<MigratedTable>& migrated_tables() {
  return kTables;
}

std::string sql_name(std::string_view name) {
  return "\"" + std::string(name) + "\"";
}

std::string column_list(const MigratedTable& t) {
  std::string s;
  for (const auto& c : t.columns) s += (s.empty() ? "" : ", ") + sql_name(c.name);
  return s;
}

std::string exact_number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("NaN");
}

std::string hex(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  s.reserve(bytes.size() * 2);
  for (const unsigned char b : bytes) s += kDigits[b >> 4], s += kDigits[b & 15];
  return s;
}

}  // namespace traverse::db
