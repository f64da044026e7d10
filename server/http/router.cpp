// Which handler answers a path, and what a request there may send: one table of routes.
#include "server/context.hpp"
#include "server/http/auth.hpp"
#include "server/http/response_cache.hpp"
#include "server/http/static_files.hpp"
#include "server/rest/live_push.hpp"
#include "server/wfs/handler.hpp"

namespace traverse::server {
namespace {

// A route's path is a prefix ending at a '/' or at the end: "/wfs" is /wfs and /wfs/…, never
// /wfsx. `rest` becomes what follows it.
bool strip(std::string_view& path, std::string_view prefix) {
  if (path.substr(0, prefix.size()) != prefix) return false;
  const std::string_view rest = path.substr(prefix.size());
  if (!rest.empty() && rest[0] != '/') return false;
  path = rest;
  return true;
}

// Bodies other than uploads and WFS requests are a few fields of JSON (a subject, a reprocess).
constexpr std::uint64_t kSmallBody = 64u << 10;
// A WFS XML request is a filter: QGIS and OWSLib send a few kB; 1 MB is far beyond any real one.
constexpr std::uint64_t kWfsBody = 1u << 20;

enum class Body { small, wfs, upload };  // how large a body a route takes

// What a request to a route may cost before its handler runs, known from its head alone.
struct Budget {
  std::optional<Access> access;  // who may send it a body (nullopt: its handler decides)
  Body body = Body::small;
  Lane lane = Lane::heavy;
};

constexpr Budget kQuick{std::nullopt, Body::small, Lane::quick};
constexpr Budget kHeavy{std::nullopt, Body::small, Lane::heavy};

bool writes(const Request& r) {
  return r.method != "GET" && r.method != "HEAD";
}

// POST to the collection is an upload; below it, changing a session is the admin's.
Budget sessions_budget(const Request& r, std::string_view rest) {
  if (rest.empty() || rest == "/") {
    if (r.method == "POST") return {Access::upload, Body::upload, Lane::heavy};
    return {Access::read, Body::small, Lane::heavy};
  }
  return {writes(r) ? Access::admin : Access::read, Body::small, Lane::heavy};
}

Budget subjects_budget(const Request& r, std::string_view) {
  return {writes(r) ? Access::admin : Access::read, Body::small, Lane::heavy};
}

// The feature services answer GETs from the response cache while the store is unchanged.
// Who may read is checked on every request; only then may a kept answer be given. (A refusal
// is the service's own: an OWS exception report or a problem document.)
Response cached(Context& c, Request& r, std::string_view rest,
                Response (*answer)(Context&, Request&, std::string_view), const char* hit) {
  if (r.method != "GET" || !c.cache || !c.cache->enabled()) return answer(c, r, rest);
  if (authorize(r, c.store, Access::read, c.options.public_read)) return answer(c, r, rest);
  // The generation before reading: a write meanwhile makes the entry stale at once.
  const std::uint64_t generation = c.store.features().generation();
  const std::string key = ResponseCache::key_of(r);
  if (auto kept = c.cache->get(key, generation)) {
    r.route = hit;
    return std::move(*kept);
  }
  Response resp = answer(c, r, rest);
  c.cache->put(key, generation, resp);
  return resp;
}

Response openapi(Context&, Request& r, std::string_view) {
  r.route = "openapi";
  Response resp = json_response(200, kOpenApiJson);
  resp.content_type = "application/vnd.oai.openapi+json;version=3.0";
  return resp;
}

Response api_other(Context&, Request& r, std::string_view rest) {
  r.route = "api-other";
  return problem(404, "Not Found",
                 "no such resource: /api/v1" + std::string(rest) + " (see /api/v1/openapi.json)");
}

using Handler = Response (*)(Context&, Request&, std::string_view rest);
using BudgetRule = Budget (*)(const Request&, std::string_view rest);

struct Route {
  std::string_view path;
  bool exact;     // the path alone, nothing below it
  Budget budget;  // unless `rule` says, from the method and what follows the path
  BudgetRule rule;
  Handler handler;
};

// Every route, in the order they are tried. What matches none is the review page's.
// Sensor Logger's push URL is often typed by hand: it is accepted without /api/v1 too.
constexpr bool kExact = true, kBelow = false;
constexpr Route kRoutes[] = {
    {"/healthz", kExact, kQuick, nullptr,
     [](Context& c, Request& r, std::string_view) {
       r.route = "healthz";
       return handle_health(c, r);
     }},
    {"/metrics", kExact, kQuick, nullptr,
     [](Context& c, Request& r, std::string_view) {
       r.route = "metrics";
       return handle_metrics(c, r);
     }},
    {"/wfs",
     kBelow,
     {Access::read, Body::wfs, Lane::heavy},
     nullptr,
     [](Context& c, Request& r, std::string_view rest) {
       return cached(c, r, rest, handle_wfs, "wfs-cached");
     }},
    {"/ogc",
     kBelow,
     {Access::read, Body::small, Lane::heavy},
     nullptr,
     [](Context& c, Request& r, std::string_view rest) {
       return cached(c, r, rest, handle_oapif, "ogc-cached");
     }},
    {"/push", kBelow, {Access::upload, Body::upload, Lane::heavy}, nullptr, handle_push},
    {"/api/v1/push", kBelow, {Access::upload, Body::upload, Lane::heavy}, nullptr, handle_push},
    {"/api/v1/sessions", kBelow, {}, sessions_budget, handle_sessions},
    {"/api/v1/subjects", kBelow, {}, subjects_budget, handle_subjects},
    {"/api/v1/config", kExact, kQuick, nullptr,
     [](Context& c, Request& r, std::string_view) { return handle_config(c, r); }},
    {"/api/v1/openapi.json", kExact, kQuick, nullptr, openapi},
    {"/api/v1/openapi", kExact, kQuick, nullptr, openapi},
    {"/api/v1", kBelow, kHeavy, nullptr, api_other},
};

const Route kPage{"", kBelow, kQuick, nullptr,
                  [](Context& c, Request& r, std::string_view) { return handle_static(c, r); }};

// The route of a path, and what follows its prefix.
const Route& find_route(std::string_view path, std::string_view& rest) {
  for (const Route& route : kRoutes) {
    rest = path;
    if (route.exact ? path == route.path : strip(rest, route.path)) {
      if (route.exact) rest = {};
      return route;
    }
  }
  rest = path;
  return kPage;
}

std::uint64_t body_limit(const Context& c, Body body) {
  switch (body) {
    case Body::small:
      return kSmallBody;
    case Body::wfs:
      return kWfsBody;
    case Body::upload:
      return static_cast<std::uint64_t>(c.options.max_upload_mb * 1024 * 1024);
  }
  return kSmallBody;
}

}  // namespace

Response handle_metrics(Context& c, Request&) {
  Response r;
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  r.body = c.metrics.render(c.store.job_counts(), c.push ? c.push->live_count() : 0);
  return r;
}

Admission admit_request(Context& c, Request& r, bool has_body) {
  std::string_view rest;
  const Route& route = find_route(r.path, rest);
  const Budget budget = route.rule ? route.rule(r, rest) : route.budget;
  Admission a;
  a.body_limit = body_limit(c, budget.body);
  a.lane = budget.lane;
  if (!has_body || !budget.access) return a;
  if (auto denied = authorize(r, c.store, *budget.access, c.options.public_read)) {
    r.route = "refused";
    a.refusal = route.path == "/wfs" ? wfs_refusal(r, *denied) : std::move(*denied);
  }
  return a;
}

Response route_request(Context& c, Request& r) {
  try {
    std::string_view rest;
    const Route& route = find_route(r.path, rest);
    return route.handler(c, r, rest);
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
