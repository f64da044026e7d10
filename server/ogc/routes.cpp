// /ogc: which OGC API – Features resource answers a path, after the token check. Parameter
// errors become 400 problem documents naming the parameter.
#include "server/http/auth.hpp"
#include "server/ogc/oapif.hpp"
#include "server/ogc/params.hpp"

namespace traverse::server {

Response handle_oapif(Context& c, Request& r, std::string_view rest) {
  using namespace oapif;
  r.route = "ogc";
  if (r.method != "GET" && r.method != "HEAD") {
    Response resp = problem(405, "Method Not Allowed",
                            r.method + " " + r.path + ": the feature service is read-only (GET)");
    resp.headers.emplace_back("Allow", "GET, HEAD");
    return resp;
  }
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
  if (!rest.empty() && rest.back() == '/' && rest != "/") rest.remove_suffix(1);
  try {
    check_format(r.query);
    if (rest.empty() || rest == "/") return landing_page(c);
    if (rest == "/conformance") return conformance(c);
    if (rest == "/api") return openapi_document(c);
    if (rest == "/collections") return collection_list(c);
    if (rest.starts_with("/collections/")) {
      std::string_view tail = rest.substr(13);
      const auto slash = tail.find('/');
      const std::string_view id = tail.substr(0, slash);
      const Collection* col = find_collection(id);
      if (!col)
        return problem(404, "Not Found",
                       "no collection '" + std::string(id) +
                           "': expected steps, trajectories, gnss_fixes or control_points");
      if (slash == std::string_view::npos) return collection_page(c, *col);
      tail.remove_prefix(slash);
      if (tail == "/items") {
        r.route = "ogc-items";
        return items_page(c, r, *col);
      }
      if (tail.starts_with("/items/") && tail.size() > 7) {
        r.route = "ogc-item";
        return item_page(c, r, *col, tail.substr(7));
      }
    }
  } catch (const ParamError& e) {
    return problem(400, "Bad Request", e.what());
  } catch (const db::QueryError& e) {
    return problem(400, "Bad Request", e.what());
  } catch (const db::ReaderBusy& e) {
    Response busy = problem(503, "Service Unavailable", e.what());
    busy.headers.emplace_back("Retry-After", "1");
    return busy;
  }
  return problem(404, "Not Found",
                 "no such resource: " + r.path + " (see " + c.base_url + "/ogc/api)");
}

}  // namespace traverse::server
