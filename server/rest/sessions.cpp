// /api/v1/sessions: uploads (stored raw and durable before the answer), the catalogue, the
// trajectory documents, the raw bytes, reprocessing and deletion.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <nlohmann/json.hpp>
#include <semaphore>
#include <thread>
#include <utility>

#include "base/number.hpp"
#include "base/utc_time.hpp"
#include "server/context.hpp"
#include "server/http/auth.hpp"
#include "server/jobs/reconstruction_job.hpp"
#include "server/rest/export.hpp"
#include "server/trajectory_crs.hpp"

namespace traverse::server {
namespace {

using nlohmann::json;

std::string iso(const std::optional<double>& unix) {
  return unix ? base::format_iso8601_utc(*unix) : std::string();
}

json session_json(const Context& c, const db::SessionRecord& s, bool full) {
  const std::string self = c.base_url + "/api/v1/sessions/" + s.id;
  json j = {{"id", s.id},
            {"client_id", s.client_id.empty() ? json(nullptr) : json(s.client_id)},
            {"status", std::string(db::to_string(s.status))},
            {"format", s.format},
            {"device_id", s.device_id.empty() ? json(nullptr) : json(s.device_id)},
            {"subject_id", s.subject_id.empty() ? json(nullptr) : json(s.subject_id)},
            {"created_at", s.created_at},
            {"updated_at", s.updated_at},
            {"start_time", s.start_unix ? json(iso(s.start_unix)) : json(nullptr)},
            {"end_time", s.end_unix ? json(iso(s.end_unix)) : json(nullptr)},
            {"steps", s.steps},
            {"distance_m", s.distance_m},
            {"duration_s", s.duration_s},
            {"raw", {{"sha256", s.raw.sha256}, {"bytes", s.raw.bytes}}},
            {"links",
             {{"self", self},
              {"trajectory", self + "/trajectory"},
              {"raw", self + "/raw"},
              {"export", self + "/export?format=gpkg"}}}};
  j["error"] = s.error.empty() ? json(nullptr) : json(s.error);
  j["bbox"] = s.bbox ? json(*s.bbox) : json(nullptr);
  if (full) {
    json summary = json::parse(s.summary_json.empty() ? "{}" : s.summary_json, nullptr, false);
    if (summary.is_discarded()) summary = json::object();
    j["summary"] = summary;
    j["calibration"] = summary.contains("calibration") ? summary["calibration"] : json::object();
    j["quality"] = summary.contains("quality") ? summary["quality"] : json::object();
    json params = json::parse(s.params_json.empty() ? "{}" : s.params_json, nullptr, false);
    j["params"] = params.is_discarded() ? json::object() : params;
  }
  return j;
}

Response json_of(int status, const json& j) {
  return json_response(status, j.dump());
}

bool is_date(std::string_view v) {
  if (v.size() != 10 || v[4] != '-' || v[7] != '-') return false;
  for (std::size_t i : {0, 1, 2, 3, 5, 6, 8, 9})
    if (v[i] < '0' || v[i] > '9') return false;
  return true;
}

// A time filter: ISO 8601 UTC, seconds since 1970, or a UTC day (YYYY-MM-DD), which stands for
// its first instant as a lower bound and its last as an upper one, so from=D&to=D is day D.
std::optional<double> time_param(const Request& r, const char* name, bool upper,
                                 std::string& error) {
  const auto v = r.param(name);
  if (!v || v->empty()) return std::nullopt;
  const auto refuse = [&] {
    error = std::string(name) + ": expected an ISO 8601 UTC time (2026-11-20T09:30:00Z), a UTC " +
            "day (2026-11-20) or seconds since 1970, found '" + *v + "'";
    return std::nullopt;
  };
  if (const auto d = base::parse_double_stod(*v)) return std::isfinite(*d) ? d : refuse();
  try {
    if (is_date(*v)) {
      const double midnight = base::parse_iso8601_utc(*v + "T00:00:00Z");
      return upper ? midnight + 86400 - 1e-3 : midnight;
    }
    return base::parse_iso8601_utc(*v);
  } catch (const std::exception&) {
    return refuse();
  }
}

std::optional<std::array<double, 4>> bbox_param(const std::string& text, std::string& error) {
  std::array<double, 4> b{};
  std::size_t pos = 0;
  for (int i = 0; i < 4; ++i) {
    const auto comma = text.find(',', pos);
    if ((i < 3) == (comma == std::string::npos)) break;
    const std::string part =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto d = base::parse_double_stod(part);
    if (!d || !std::isfinite(*d)) break;
    b[static_cast<std::size_t>(i)] = *d;
    if (i == 3) {
      if (b[0] > b[2] || b[1] > b[3]) {
        error =
            "bbox: expected min_lon,min_lat,max_lon,max_lat with min <= max, found '" + text + "'";
        return std::nullopt;
      }
      return b;
    }
    pos = comma + 1;
  }
  error = "bbox: expected four numbers min_lon,min_lat,max_lon,max_lat, found '" + text + "'";
  return std::nullopt;
}

std::string content_type_of(const std::string& format) {
  if (format == "native" || format == "traverse-session/1" || format == "sensorlogger-json")
    return "application/json";
  if (format == "sensorlogger-zip") return "application/zip";
  if (format == "sensorlogger-push") return "application/x-ndjson";
  return "text/plain; charset=utf-8";
}

bool is_upload_format(const std::string& format) {
  static const char* formats[] = {
      "auto",         "native",           "traverse-session/1", "getsensordata",
      "sensorlogger", "sensorlogger-zip", "sensorlogger-json"};
  bool known = false;
  for (const char* f : formats) known = known || format == f;
  return known;
}

// The reconstruction parameters an upload may give in its query (the mode); a 400 for others.
std::optional<Response> take_upload_params(const Request& r, ReconstructionParams& params) {
  if (auto m = r.param("mode")) {
    const auto mode = engine::mode_from_string(*m);
    if (!mode)
      return problem(400, "Bad Request", "mode: expected post or realtime, found '" + *m + "'");
    params.mode = *mode;
  }
  return std::nullopt;
}

using Clock = std::chrono::steady_clock;

std::string ms_since(Clock::time_point t) {
  return std::to_string(static_cast<int>(
             std::chrono::duration<double, std::milli>(Clock::now() - t).count())) +
         " ms";
}

// At most one upload per core between its parse and its hand-over: a burst of large uploads
// waits here instead of holding every parsed session in memory at once.
class ParseSlot {
 public:
  ParseSlot() { slots().acquire(); }
  ~ParseSlot() { slots().release(); }
  ParseSlot(const ParseSlot&) = delete;
  ParseSlot& operator=(const ParseSlot&) = delete;

 private:
  static std::counting_semaphore<64>& slots() {
    static std::counting_semaphore<64> s(
        std::clamp(static_cast<std::ptrdiff_t>(std::thread::hardware_concurrency()),
                   std::ptrdiff_t{1}, std::ptrdiff_t{64}));
    return s;
  }
};

struct ReceivedUpload {
  std::optional<ParsedUpload> parsed;  // nullopt: refused, for `error`
  InputError error;
  db::RawRef raw;  // stored whether or not it parsed
};

// The raw bytes are hashed and written durably while they are parsed (an hour's upload:
// 0.2 s to parse, 0.25 s to hash, 0.4 s to reach the disk); the timings go to the log note.
ReceivedUpload parse_while_storing(Context& c, Request& r, const std::string& format) {
  const auto t_parse = Clock::now();
  auto stored =
      std::async(std::launch::async, [&c, &body = r.body] { return c.store.put_raw(body); });
  // A zip export may inflate to 4 times the upload limit: Sensor Logger's CSVs deflate about
  // 2.3:1 (the shared sample export), so an export at the limit inflates to ~2.3 times it;
  // 4 leaves room for more repetitive data while bounding what a small archive can cost.
  const api::InflateBudget budget{
      4 * static_cast<std::uint64_t>(c.options.max_upload_mb * 1024 * 1024),
      "4 times --max-upload-mb"};
  ReceivedUpload up;
  up.parsed = parse_upload(r.body, format, up.error, budget);
  r.log_note =
      "body " + std::to_string(static_cast<int>(r.body_ms)) + " ms, parse " + ms_since(t_parse);
  up.raw = stored.get();
  r.log_note += ", durable " + ms_since(t_parse);
  return up;
}

// The device an upload names, as the accounts keep it: its words, which the devices table holds.
void remember_device(Context& c, const engine::Device& device) {
  if (device.id.empty()) return;
  db::DeviceRecord d;
  d.id = device.id;
  d.model = device.model;
  d.placement = std::string(to_string(device.placement));
  d.forward_axis = device.forward_axis;
  c.store.touch_device(d);
}

// A parsed upload into the catalogue: 201 and its job queued, 200 for the same bytes again,
// 409 for another recording under the same client id.
Response catalogue_upload(Context& c, Request& r, const std::string& scope,
                          const ReconstructionParams& params, ParsedUpload parsed,
                          const db::RawRef& raw) {
  const engine::Session& s = parsed.session;
  db::NewSession ns;
  ns.client_id = s.id;
  ns.format = parsed.format;
  ns.device_id = s.device.id;
  ns.subject_id = s.subject.id;
  ns.params_json = params_json(params);
  ns.token_id = scope;
  const auto t_store = Clock::now();
  ns.raw = raw;
  const db::CreateResult created = c.store.create_session(ns);
  r.log_note += ", catalogue " + ms_since(t_store);
  if (created.outcome == db::CreateOutcome::conflict) {
    c.store.drop_raw_if_unreferenced(ns.raw.sha256);
    return problem(409, "Conflict",
                   "id '" + s.id + "' is already the client id of session " + created.session.id +
                       ", whose raw bytes differ from this upload's (sha256 " +
                       created.session.raw.sha256 + " vs " + ns.raw.sha256 + ")");
  }
  remember_device(c, s.device);
  json j = session_json(c, created.session, false);
  j["notes"] = parsed.notes;
  if (created.outcome == db::CreateOutcome::created && c.workers) {
    // The worker takes the session as parsed here instead of reading and parsing it again.
    c.workers->hand_over(created.session.id,
                         std::make_shared<engine::Session>(std::move(parsed.session)));
    c.workers->notify();
  }
  Response resp = json_of(created.outcome == db::CreateOutcome::created ? 201 : 200, j);
  resp.headers.emplace_back("Location", c.base_url + "/api/v1/sessions/" + created.session.id);
  return resp;
}

Response upload(Context& c, Request& r) {
  db::TokenRecord who;
  if (auto denied = authorize(r, c.store, Access::upload, false, &who)) return *denied;
  // A device token's upload is compared with its own sessions only (the same bytes or client
  // id of another device's make a session of its own); an admin token's with every session.
  const std::string scope = upload_scope(who);
  if (r.body.empty())
    return problem(400, "Bad Request",
                   "the body is empty: expected a session (native JSON, GetSensorData log, "
                   "Sensor Logger zip or JSON export)");
  const std::string format = r.param("format").value_or("auto");
  if (!is_upload_format(format))
    return problem(400, "Bad Request",
                   "format: expected auto, native, getsensordata, sensorlogger-zip or "
                   "sensorlogger-json, found '" +
                       format + "'");
  ReconstructionParams params;
  if (auto refused = take_upload_params(r, params)) return *refused;
  const ParseSlot slot;
  ReceivedUpload up = parse_while_storing(c, r, format);
  if (!up.parsed) {
    c.store.drop_raw_if_unreferenced(up.raw.sha256);  // a refused upload's file goes again
    return problem(up.error.status,
                   up.error.status == 422 ? "Unprocessable Content" : "Bad Request",
                   up.error.detail);
  }
  return catalogue_upload(c, r, scope, params, std::move(*up.parsed), up.raw);
}

Response list(Context& c, Request& r) {
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
  db::SessionQuery q;
  std::string error;
  static const char* known[] = {"device", "subject", "status", "from", "to",
                                "bbox",   "limit",   "after",  "token"};
  for (const auto& [k, v] : r.query) {
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok)
      return problem(400, "Bad Request",
                     "unknown parameter '" + k +
                         "' (expected device, subject, status, from, to, bbox, limit, after)");
  }
  q.device_id = r.param("device").value_or("");
  q.subject_id = r.param("subject").value_or("");
  if (auto st = r.param("status"); st && !st->empty()) {
    q.status = db::session_status_from(*st);
    if (!q.status)
      return problem(
          400, "Bad Request",
          "status: expected live, queued, processing, done or failed, found '" + *st + "'");
  }
  q.from_unix = time_param(r, "from", false, error);
  if (error.empty()) q.to_unix = time_param(r, "to", true, error);
  if (error.empty() && q.from_unix && q.to_unix && *q.from_unix > *q.to_unix)
    error = "from: expected a time at or before to (" + *r.param("to") + "), found '" +
            *r.param("from") + "'";
  if (!error.empty()) return problem(400, "Bad Request", error);
  if (auto b = r.param("bbox")) {
    q.bbox = bbox_param(*b, error);
    if (!q.bbox) return problem(400, "Bad Request", error);
  }
  if (auto l = r.param("limit")) {
    char* end = nullptr;
    const long v = std::strtol(l->c_str(), &end, 10);
    if (l->empty() || *end || v < 1 || v > 1000)
      return problem(400, "Bad Request",
                     "limit: expected an integer from 1 to 1000, found '" + *l + "'");
    q.limit = static_cast<int>(v);
  }
  q.after = r.param("after").value_or("");
  db::SessionPage page;
  try {
    page = c.store.sessions(q);
  } catch (const db::StoreError& e) {
    // A cursor naming no session is the client's; any other failure is the server's own, and
    // its text (SQL) stays in the log.
    const std::string what = e.what();
    if (what.rfind("invalid paging cursor", 0) != 0) throw;
    return problem(400, "Bad Request", "after: " + what);
  }
  json items = json::array();
  for (const auto& s : page.sessions) items.push_back(session_json(c, s, false));
  json next = nullptr;
  if (!page.next.empty()) {
    std::string url = c.base_url + "/api/v1/sessions?";
    for (const auto& [k, v] : r.query)
      if (k != "after") url += url_encode(k) + "=" + url_encode(v) + "&";  // (no token: http.hpp)
    next = url + "after=" + url_encode(page.next);
  }
  return json_of(200, {{"sessions", items}, {"next", next}});
}

Response not_found(const std::string& id) {
  return problem(404, "Not Found", "no session with id '" + id + "'");
}

// /sessions: the upload and the catalogue.
Response collection(Context& c, Request& r) {
  r.route = "sessions";
  if (r.method == "POST") return upload(c, r);
  if (r.method == "GET") return list(c, r);
  return problem(405, "Method Not Allowed", r.method + " /api/v1/sessions: use GET or POST");
}

// /sessions/{id}: the catalogue entry, with its summary; deletion.
Response one_session(Context& c, Request& r, const std::string& id) {
  r.route = "session";
  if (r.method == "GET") {
    if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
    const auto s = c.store.session(id);
    if (!s) return not_found(id);
    return json_of(200, session_json(c, *s, true));
  }
  if (r.method == "DELETE") {
    if (auto denied = authorize(r, c.store, Access::admin, false)) return *denied;
    if (!c.store.delete_session(id)) return not_found(id);
    Response resp;
    resp.status = 204;
    resp.content_type.clear();
    return resp;
  }
  return problem(405, "Method Not Allowed", r.method + " on a session: use GET or DELETE");
}

// /sessions/{id}/trajectory: the stored GeoJSON, in another CRS when asked.
Response trajectory(Context& c, Request& r, const std::string& id) {
  r.route = "trajectory";
  if (r.method != "GET") return problem(405, "Method Not Allowed", "use GET");
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
  const auto s = c.store.session(id);
  if (!s) return not_found(id);
  std::string doc = c.store.trajectory_geojson(id);
  if (doc.empty())
    return problem(404, "Not Found",
                   "session " + id + " has no trajectory yet (status " +
                       std::string(db::to_string(s->status)) +
                       (s->error.empty() ? "" : ": " + s->error) + ")");
  if (auto crs = r.param("crs"); crs && !crs->empty() && *crs != "EPSG:4326") {
    try {
      doc = trajectory_in_crs(doc, *crs);
    } catch (const std::invalid_argument& e) {
      return problem(400, "Bad Request", std::string("crs: ") + e.what());
    }
  }
  Response resp = json_response(200, std::move(doc));
  resp.content_type = "application/geo+json";
  return resp;
}

// /sessions/{id}/raw: the bytes as uploaded.
Response raw_bytes(Context& c, Request& r, const std::string& id) {
  r.route = "raw";
  if (r.method != "GET") return problem(405, "Method Not Allowed", "use GET");
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
  const auto s = c.store.session(id);
  if (!s) return not_found(id);
  Response resp;
  if (s->format == "sensorlogger-push") {
    // The messages as they came, one a line, in messageId order.
    for (const auto& m : c.store.push_messages(id)) {
      resp.body += c.store.read_raw(m.raw.sha256);
      resp.body += '\n';
    }
  } else {
    resp.body = c.store.read_raw(s->raw.sha256);
    resp.headers.emplace_back("ETag", "\"" + s->raw.sha256 + "\"");
  }
  resp.content_type = content_type_of(s->format);
  return resp;
}

// /sessions/{id}/reprocess: queued again with new parameters.
Response reprocess(Context& c, Request& r, const std::string& id) {
  r.route = "reprocess";
  if (r.method != "POST") return problem(405, "Method Not Allowed", "use POST");
  if (auto denied = authorize(r, c.store, Access::admin, false)) return *denied;
  const auto s = c.store.session(id);
  if (!s) return not_found(id);
  if (s->status == db::SessionStatus::live)
    return problem(409, "Conflict", "session " + id + " is still live: finish it first");
  std::string error;
  auto params = parse_params(r.body, error);
  if (!params) return problem(400, "Bad Request", error);
  if (!c.store.reprocess(id, params_json(*params))) return not_found(id);
  if (c.workers) c.workers->notify();
  return json_of(202, session_json(c, *c.store.session(id), true));
}

using SessionResource = Response (*)(Context&, Request&, const std::string& id);

// What follows /sessions/{id}, and who answers it.
constexpr std::pair<std::string_view, SessionResource> kSessionResources[] = {
    {"", one_session},
    {"trajectory", trajectory},
    {"export", handle_export},
    {"raw", raw_bytes},
    {"reprocess", reprocess}};

}  // namespace

Response handle_sessions(Context& c, Request& r, std::string_view rest) {
  // rest: "" | "/{id}" | "/{id}/trajectory" | "/{id}/raw" | "/{id}/export" | "/{id}/reprocess"
  if (rest.empty() || rest == "/") return collection(c, r);
  rest.remove_prefix(1);
  const auto slash = rest.find('/');
  const std::string id(rest.substr(0, slash));
  const std::string_view what = slash == std::string_view::npos ? "" : rest.substr(slash + 1);
  for (const auto& [name, resource] : kSessionResources)
    if (what == name) return resource(c, r, id);
  r.route = "session-other";
  return problem(404, "Not Found",
                 "no such resource: /api/v1/sessions/" + id + "/" + std::string(what));
}

}  // namespace traverse::server
