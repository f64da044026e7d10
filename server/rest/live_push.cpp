// Sensor Logger HTTP Push: live sessions reconstructed as the messages come (the engine's real-
// time mode), finished by a request or an idle timeout, then post-processed like an upload.
#include "server/rest/live_push.hpp"

#include <chrono>
#include <cmath>
#include <set>

#include "api/sensorlogger_push.hpp"
#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "geo/start_position.hpp"
#include "server/context.hpp"
#include "server/http/auth.hpp"
#include "server/jobs/building_walls.hpp"
#include "server/jobs/reconstruction_job.hpp"
#include "server/jobs/workers.hpp"

namespace traverse::server {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

// A message for a recording whose server session is no longer live.
Response finished_conflict(const std::string& client_id, const db::SessionRecord& session) {
  return problem(409, "Conflict",
                 "push session '" + client_id + "' was finished (server session " + session.id +
                     ", status " + std::string(db::to_string(session.status)) +
                     "); start a new recording");
}

}  // namespace

// One live session: its messages so far and a real-time engine fed in time order.
struct LivePush::Live {
  std::string scope;  // the token whose session it is (upload_scope), for the caps below
  std::mutex mu;
  api::PushAssembler assembler;
  std::unique_ptr<engine::Engine> engine;
  engine::Reconstruction so_far;
  engine::Session meta;  // ids and t0 for the rows
  std::chrono::steady_clock::time_point stored{};
  std::set<std::int64_t> seen;  // the messageIds given to the assembler

  bool field_known = false, walls_known = false;

  // The Earth's field where the walk is, and the walls of the building's stored sessions
  // (building_walls.hpp): an upload knows them before its first sample, a live session from its
  // first fix on (as geo::start_position would find them after the walk): the field from any
  // fix, the walls from one reported within kBuildingStartAccuracyM.
  void place(const api::SensorSample& fix, const db::Catalogue& catalogue, const std::string& id) {
    if (!field_known && geo::places(fix.lat, fix.lon, fix.h_acc_m)) {
      field_known = true;
      const double alt = std::isfinite(fix.alt) ? fix.alt : 0.0;
      const double when = meta.t0_unix.value_or(0.0) + fix.t;
      // Outside the model's years the job's post-processing says so; live, no declination.
      if (const auto f = geo::earth_field_at(fix.lat, fix.lon, alt, when))
        engine->set_earth_field(f->declination_deg, f->strength_ut, f->dip_deg);
    }
    if (!walls_known && geo::places(fix.lat, fix.lon, fix.h_acc_m, kBuildingStartAccuracyM)) {
      walls_known = true;
      const engine::WallEvidence walls = walls_near(catalogue, fix.lat, fix.lon, id);
      if (const auto g = learnt_grid_azimuth_deg(walls)) engine->set_grid(*g, walls.sessions);
    }
  }

  void feed(const std::vector<api::SensorSample>& samples, const db::Catalogue& catalogue,
            const std::string& id) {
    if (!engine) {
      meta.t0_unix = static_cast<double>(assembler.t0_ns()) * 1e-9;
      engine::EngineConfig config = config_for(meta);
      engine = std::make_unique<engine::Engine>(config);
    }
    for (const auto& s : samples) {
      if (s.kind == api::SensorSample::Kind::gnss && !walls_known) place(s, catalogue, id);
      api::push_to(*engine, s);
    }
    for (auto& st : engine->take_steps()) so_far.steps.push_back(std::move(st));
    for (auto& fx : engine->take_fixes()) so_far.fixes.push_back(std::move(fx));
    so_far.summary = engine->summary();
  }

  // The first message this process sees of a session: the recording's ids.
  void begin(const api::PushMessage& first, const std::string& device) {
    meta.id = first.session_id;
    meta.format = "sensorlogger-push";
    meta.gyroscope_bias_removed = true;  // Sensor Logger pushes the OS's calibrated gyroscope
    meta.device.id = device;
  }

  // Adds `current` and every stored message of the session this engine has not seen: the ones
  // other instances behind the same load balancer took (and stored), the ones stored before a
  // restart, and the ones of concurrent requests here that are still on their way to the lock.
  // The assembler puts them in messageId order; only the raw bytes of the unseen are read.
  void catch_up(api::PushMessage current, const db::Store& store, const std::string& id) {
    const bool current_unseen = !seen.count(current.message_id);
    for (const auto& m : store.push_messages(id))
      if (m.message_id != current.message_id && seen.insert(m.message_id).second)
        assembler.add(api::parse_sensorlogger_push(store.read_raw(m.raw.sha256)));
    if (current_unseen) {
      seen.insert(current.message_id);
      assembler.add(std::move(current));
    }
  }

  // The live trajectory is stored at most twice a second: each store rewrites the rows.
  void store_if_due(db::Store& store, const std::string& id) {
    const auto now = std::chrono::steady_clock::now();
    if (!engine || now - stored <= std::chrono::milliseconds(500)) return;
    const geo::Placement placement = geo::place(so_far.steps, so_far.summary.anchor, "");
    store.store_partial(id, result_rows(meta, so_far, placement, engine::Mode::realtime, ""));
    stored = now;
  }
};

LivePush::LivePush(db::Store& store, std::function<void(const std::string&)> log)
    : store_(store), log_(std::move(log)) {}
LivePush::~LivePush() = default;

int LivePush::live_count() const {
  db::SessionQuery q;
  q.status = db::SessionStatus::live;
  q.limit = 1000;
  return static_cast<int>(store_.sessions(q).sessions.size());
}

Response LivePush::message(const Request& r, const std::string& device_hint,
                           const std::string& scope) {
  api::PushMessage msg;
  try {
    msg = api::parse_sensorlogger_push(r.body);
  } catch (const api::ParseError& e) {
    return problem(400, "Bad Request", e.what());
  }
  if (msg.session_id.empty())
    return problem(400, "Bad Request",
                   "sessionId: expected the recording's session id, found none");
  const std::string device = !msg.device_id.empty() ? msg.device_id : device_hint;
  std::optional<db::SessionRecord> session = store_.live_session(device, msg.session_id, scope);
  if (session && session->status != db::SessionStatus::live) {
    forget(session->id);  // another instance finished it
    return finished_conflict(msg.session_id, *session);
  }
  if (!session) {
    if (auto refusal = over_live_limits(scope)) return *refusal;
  }
  const db::RawRef raw = store_.put_raw(r.body);
  if (!session) {
    session.emplace();
    if (auto refusal = open_session(msg.session_id, device, scope, raw, *session)) return *refusal;
  }
  const std::string id = session->id;
  if (!store_.add_push_message(id, {msg.message_id, raw}))
    return json_response(200, "{\"session_id\":" + quoted(id) + ",\"duplicate\":true}");

  const auto [live, fresh] = live_for(id, scope);
  std::lock_guard lock(live->mu);
  try {
    if (fresh) live->begin(msg, device);
    live->catch_up(std::move(msg), store_, id);
    const auto ready = live->assembler.take_ready();
    if (!ready.empty()) live->feed(ready, store_, id);
    live->store_if_due(store_, id);
  } catch (const std::exception& e) {
    log_("push session " + id + ": " + e.what());
  }
  return json_response(200, "{\"session_id\":" + quoted(id) + "}");
}

std::optional<Response> LivePush::open_session(const std::string& client_id,
                                               const std::string& device, const std::string& scope,
                                               const db::RawRef& raw, db::SessionRecord& session) {
  db::NewSession ns;
  ns.client_id = client_id;
  ns.format = "sensorlogger-push";
  ns.device_id = device;
  ns.raw = raw;
  ns.status = db::SessionStatus::live;
  ns.params_json = params_json(ReconstructionParams{});
  ns.token_id = scope;
  const db::CreateResult created = store_.create_session(ns);
  auto again = store_.live_session(device, client_id, scope);
  if (created.outcome == db::CreateOutcome::created ||
      created.session.status == db::SessionStatus::live) {
    session = created.session;
  } else if (again && again->status == db::SessionStatus::live) {
    session = *again;  // created meanwhile by a concurrent first message
  } else {
    store_.drop_raw_if_unreferenced(raw.sha256);
    return finished_conflict(client_id, created.session);
  }
  if (!device.empty()) {
    db::DeviceRecord d;
    d.id = device;
    d.model = "Sensor Logger";
    store_.touch_device(d);
  }
  return std::nullopt;
}

LivePush::LiveSlot LivePush::live_for(const std::string& id, const std::string& scope) {
  std::lock_guard lock(mu_);
  auto& slot = live_[id];
  if (slot) return {slot, false};
  slot = std::make_shared<Live>();
  slot->scope = scope;
  return {slot, true};
}

std::optional<Response> LivePush::over_live_limits(const std::string& scope) const {
  std::size_t mine = 0, all = 0;
  {
    std::lock_guard lock(mu_);
    all = live_.size();
    if (!scope.empty())
      for (const auto& [id, live] : live_) mine += live->scope == scope;
  }
  Response busy;
  if (!scope.empty() && mine >= kMaxLivePerToken) {
    busy = problem(429, "Too Many Requests",
                   "this token has " + std::to_string(mine) +
                       " live push sessions open, the most one device may; finish one "
                       "(POST …/push/sensorlogger/{sessionId}/finish) or let it go idle");
  } else if (all >= kMaxLive) {
    busy = problem(503, "Service Unavailable",
                   "the server follows " + std::to_string(all) +
                       " live push sessions, the most it may at once; try again shortly");
  } else {
    return std::nullopt;
  }
  busy.headers.emplace_back("Retry-After", "10");
  return busy;
}

void LivePush::forget(const std::string& session_id) {
  std::lock_guard lock(mu_);
  live_.erase(session_id);
}

bool LivePush::close(const std::string& session_id) {
  forget(session_id);
  const bool closed = store_.close_push(session_id);
  if (closed && workers_) workers_->notify();
  return closed;
}

Response LivePush::finish(const std::string& id, const std::string& scope) {
  const auto in_scope = [&](const db::SessionRecord& r) {
    return scope.empty() || r.token_id == scope;
  };
  std::optional<db::SessionRecord> s = store_.session(id);
  if (!s || s->format != "sensorlogger-push" || !in_scope(*s)) {
    s.reset();
    db::SessionQuery q;
    q.status = db::SessionStatus::live;
    q.limit = 1000;
    for (const auto& c : store_.sessions(q).sessions)
      if (c.client_id == id && in_scope(c)) s = c;
  }
  if (!s) return problem(404, "Not Found", "no live push session '" + id + "'");
  if (s->status != db::SessionStatus::live)
    return problem(409, "Conflict",
                   "push session '" + id + "' is already finished (status " +
                       std::string(db::to_string(s->status)) + ")");
  close(s->id);
  log_("push session " + s->id + " finished; post-processing queued");
  return json_response(202, "{\"session_id\":" + quoted(s->id) + ",\"status\":\"queued\"}");
}

void LivePush::finish_idle(double idle_s) {
  // Every instance sweeps: the one whose close ends the session live says so.
  for (const auto& id : store_.idle_live_sessions(idle_s))
    if (close(id))
      log_("push session " + id + " idle for " + std::to_string(static_cast<int>(idle_s)) +
           " s: finished; post-processing queued");
  // Engines of sessions another instance finished (or deleted): no message comes for them here.
  std::vector<std::string> held;
  {
    std::lock_guard lock(mu_);
    for (const auto& [id, live] : live_) held.push_back(id);
  }
  for (const auto& id : held)
    if (const auto s = store_.session(id); !s || s->status != db::SessionStatus::live) forget(id);
}

engine::Session LivePush::assemble(const std::string& session_id) const {
  api::PushAssembler assembler;
  for (const auto& m : store_.push_messages(session_id))
    assembler.add(api::parse_sensorlogger_push(store_.read_raw(m.raw.sha256)));
  engine::Session s = assembler.build();
  if (const auto rec = store_.session(session_id)) {
    if (s.id.empty()) s.id = rec->client_id;
    if (s.device.id.empty()) s.device.id = rec->device_id;
  }
  return s;
}

Response handle_push(Context& c, Request& r, std::string_view rest) {
  // /push/sensorlogger, /push/sensorlogger/{sessionId}/finish
  r.route = "push";
  if (rest.substr(0, 13) != "/sensorlogger")
    return problem(404, "Not Found", "expected /api/v1/push/sensorlogger");
  rest.remove_prefix(13);
  if (r.method != "POST") return problem(405, "Method Not Allowed", "use POST");
  db::TokenRecord who;
  if (auto denied = authorize(r, c.store, Access::upload, false, &who)) return *denied;
  const std::string scope = upload_scope(who);
  if (rest.empty() || rest == "/") return c.push->message(r, r.param("device").value_or(""), scope);
  const std::string_view suffix = "/finish";
  if (rest.size() > suffix.size() + 1 && rest.substr(rest.size() - suffix.size()) == suffix) {
    r.route = "push-finish";
    return c.push->finish(std::string(rest.substr(1, rest.size() - suffix.size() - 1)), scope);
  }
  return problem(404, "Not Found", "expected /api/v1/push/sensorlogger/{sessionId}/finish");
}

}  // namespace traverse::server
