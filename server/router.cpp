// Which handler answers a path.
#include "server/auth.hpp"
#include "server/context.hpp"
#include "server/live_push.hpp"
#include "server/response_cache.hpp"
#include "server/static_files.hpp"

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
    const std::uint64_t generation = c.store.generation();  // before reading: a write meanwhile
    const std::string key = ResponseCache::key_of(r);       // makes the entry stale at once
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
