// Which handler answers a path.
#include "server/context.hpp"
#include "server/http/auth.hpp"
#include "server/http/response_cache.hpp"
#include "server/http/static_files.hpp"
#include "server/rest/live_push.hpp"
#include "server/wfs/handler.hpp"

namespace traverse::server {
namespace {

bool strip(std::string_view& path, std::string_view prefix) {
  if (path.substr(0, prefix.size()) != prefix) return false;
  const std::string_view rest = path.substr(prefix.size());
  if (!rest.empty() && rest[0] != '/') return false;
  path = rest;
  return true;
}

}  // namespace

Response handle_metrics(Context& c, Request&) {
  Response r;
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  r.body = c.metrics.render(c.store.job_counts(), c.push ? c.push->live_count() : 0);
  return r;
}

Response handle_api(Context& c, Request& r, std::string_view rest, std::string& route) {
  if (strip(rest, "/sessions")) return handle_sessions(c, r, rest, route);
  if (strip(rest, "/subjects")) return handle_subjects(c, r, rest, route);
  if (strip(rest, "/push")) return handle_push(c, r, rest, route);
  if (rest == "/config") return handle_config(c, r, route);
  if (rest == "/openapi.json" || rest == "/openapi") {
    route = "openapi";
    Response resp = json_response(200, kOpenApiJson);
    resp.content_type = "application/vnd.oai.openapi+json;version=3.0";
    return resp;
  }
  route = "api-other";
  return problem(404, "Not Found",
                 "no such resource: /api/v1" + std::string(rest) + " (see /api/v1/openapi.json)");
}

namespace {

Response answer_request(Context& c, Request& r, std::string& route) {
  std::string_view path = r.path;
  if (path == "/healthz") {
    route = "healthz";
    return handle_health(c, r);
  }
  if (path == "/metrics") {
    route = "metrics";
    return handle_metrics(c, r);
  }
  if (strip(path, "/api/v1")) return handle_api(c, r, path, route);
  if (std::string_view p = path; strip(p, "/wfs") || strip(p, "/ogc")) {
    const bool wfs = path.substr(0, 4) == "/wfs";
    auto answer = [&] {
      std::string_view rest = path.substr(4);
      return wfs ? handle_wfs(c, r, rest, route) : handle_oapif(c, r, rest, route);
    };
    if (r.method != "GET" || !c.cache || !c.cache->enabled()) return answer();
    // Who may read is checked on every request; only then may a kept answer be given.
    // (A refusal is the service's own: an OWS exception report or a problem document.)
    if (authorize(r, c.store, Access::read, c.options.public_read)) return answer();
    // The generation before reading: a write meanwhile makes the entry stale at once.
    const std::uint64_t generation = c.store.features().generation();
    const std::string key = ResponseCache::key_of(r);
    if (auto kept = c.cache->get(key, generation)) {
      route = wfs ? "wfs-cached" : "ogc-cached";
      return std::move(*kept);
    }
    Response resp = answer();
    c.cache->put(key, generation, resp);
    return resp;
  }
  // Sensor Logger's push URL is often typed by hand: accept it without the /api/v1 prefix too.
  if (strip(path, "/push")) return handle_push(c, r, path, route);
  // Everything else is the review page (web-dist): its files, and index.html for its routes.
  return handle_static(c, r, route);
}

}  // namespace

namespace {

// Bodies other than uploads and WFS requests are a few fields of JSON (a subject, a reprocess).
constexpr std::uint64_t kSmallBody = 64u << 10;
// A WFS XML request is a filter: QGIS and OWSLib send a few kB; 1 MB is far beyond any real one.
constexpr std::uint64_t kWfsBody = 1u << 20;

struct RouteBudget {
  std::optional<Access> access;  // who may send it a body (nullopt: its handler decides)
  std::uint64_t body_limit = kSmallBody;
  Lane lane = Lane::heavy;
};

RouteBudget budget_of(const Context& c, const Request& r) {
  std::string_view path = r.path;
  const std::uint64_t upload = static_cast<std::uint64_t>(c.options.max_upload_mb * 1024 * 1024);
  if (path == "/healthz" || path == "/metrics") return {std::nullopt, kSmallBody, Lane::quick};
  if (std::string_view p = path; strip(p, "/wfs")) return {Access::read, kWfsBody, Lane::heavy};
  if (std::string_view p = path; strip(p, "/ogc")) return {Access::read, kSmallBody, Lane::heavy};
  if (std::string_view p = path; strip(p, "/push")) return {Access::upload, upload, Lane::heavy};
  if (!strip(path, "/api/v1")) return {std::nullopt, kSmallBody, Lane::quick};  // the page
  if (strip(path, "/push")) return {Access::upload, upload, Lane::heavy};
  if (path == "/sessions" || path == "/sessions/") {
    if (r.method == "POST") return {Access::upload, upload, Lane::heavy};
    return {Access::read, kSmallBody, Lane::heavy};
  }
  if (strip(path, "/sessions") || strip(path, "/subjects")) {
    const bool writes = r.method != "GET" && r.method != "HEAD";
    return {writes ? Access::admin : Access::read, kSmallBody, Lane::heavy};
  }
  if (path == "/config" || path == "/openapi.json" || path == "/openapi")
    return {std::nullopt, kSmallBody, Lane::quick};
  return {std::nullopt, kSmallBody, Lane::heavy};
}

}  // namespace

Admission admit_request(Context& c, Request& r, bool has_body) {
  const RouteBudget budget = budget_of(c, r);
  Admission a;
  a.body_limit = budget.body_limit;
  a.lane = budget.lane;
  if (!has_body || !budget.access) return a;
  if (auto denied = authorize(r, c.store, *budget.access, c.options.public_read)) {
    r.route = "refused";
    std::string_view p = r.path;
    a.refusal = strip(p, "/wfs") ? wfs_refusal(r, *denied) : std::move(*denied);
  }
  return a;
}

Response route_request(Context& c, Request& r, std::string& route) {
  try {
    return answer_request(c, r, route);
  } catch (const db::StorageFull& e) {
    // Nothing was stored (each write is one transaction): the client may send it again. Which
    // file could not be written is the operator's to read, in the log, not the client's.
    r.log_note = e.what();
    Response resp =
        problem(507, "Insufficient Storage",
                "the server's storage is full; nothing was stored, send it again later");
    resp.headers.emplace_back("Retry-After", "60");
    return resp;
  }
}

}  // namespace traverse::server
