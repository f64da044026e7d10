#pragma once
// What every handler may use: the settings, the store, the workers to wake, the metrics.
#include <string>

#include "db/store.hpp"
#include "server/http/http.hpp"
#include "server/http/metrics.hpp"
#include "server/http/server.hpp"
#include "server/jobs/workers.hpp"
#include "server/options.hpp"

namespace traverse::server {

class LivePush;
class ResponseCache;

struct Context {
  ServerOptions options;
  std::string base_url;  // public URL without a trailing slash
  db::Store& store;
  Metrics& metrics;
  WorkerPool* workers = nullptr;
  LivePush* push = nullptr;
  ResponseCache* cache = nullptr;  // feature-service answers until the store changes
};

// Handlers of the REST API (rest/). `rest` is the path after their route's prefix; each sets
// `Request::route`, the label of its metrics.
Response handle_sessions(Context& c, Request& r, std::string_view rest);
Response handle_subjects(Context& c, Request& r, std::string_view rest);
Response handle_push(Context& c, Request& r, std::string_view rest);
Response handle_health(Context& c, Request& r);
// OGC API – Features (ogc/). `rest` is the path after /ogc.
Response handle_oapif(Context& c, Request& r, std::string_view rest);
Response handle_metrics(Context& c, Request& r);
// The Web Feature Service (wfs/handler.cpp). `rest` is the path after /wfs.
Response handle_wfs(Context& c, Request& r, std::string_view rest);
// Everything: the route table (http/router.cpp).
Response route_request(Context& c, Request& r);
// What a request may send, from its headers: its route's body limit and lane, and, when it
// announces a body, whether its token may send one there (HttpServer's Admit).
Admission admit_request(Context& c, Request& r, bool has_body);

// The OpenAPI document (generated from api/openapi.yaml at build time).
extern const char* const kOpenApiJson;

}  // namespace traverse::server
