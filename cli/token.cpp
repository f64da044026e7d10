// traverse token: the server's access tokens (stored hashed; a new token is shown once).
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "cli/cli.hpp"
#include "db/store.hpp"
#include "server/http/auth.hpp"
#include "server/options.hpp"

namespace traverse::cli {
namespace {

constexpr const char* kHelp =
    R"(usage: traverse token create --name NAME --role device|reader|admin [--data DIR|--store URI]
       traverse token list [--data DIR|--store URI]
       traverse token revoke ID|NAME [--data DIR|--store URI]
Manages the tokens of a Traverse server's data directory (default ./traverse-data, or
TRAVERSE_DATA_DIR), or of its PostgreSQL store when it has one: --store (or TRAVERSE_STORE)
postgresql://USER[:PASSWORD]@HOST[:PORT]/DATABASE, the URI `traverse serve --store` takes.
Only a token's SHA-256 is stored: `create` prints the new token as the last line of its
output, once. Roles: device may upload and push sessions, reader may read
(REST, WFS, OGC API), admin may do everything (reprocess, delete, subjects).
Clients send a token as "Authorization: Bearer TOKEN", as HTTP Basic with any user name and
the token as password (QGIS, GDAL), or as ?token=TOKEN (Sensor Logger's push URL).
A name stays with one token, revoked or not (a new device token needs a new name).
The server need not be stopped: tokens take effect at once (on every server sharing a
PostgreSQL store). `create` makes the data directory when there is none yet; `list` and
`revoke` need an existing one (a PostgreSQL database gets the schema when it has none).
)";

}  // namespace

int token_main(const Args& args) {
  std::string action, data, store_uri, name, role_text, target, value;
  if (const char* d = std::getenv("TRAVERSE_DATA_DIR"); d && *d) data = d;
  if (const char* s = std::getenv("TRAVERSE_STORE"); s && *s) store_uri = s;
  if (data.empty()) data = "./traverse-data";
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (asks_for_help(a)) return print_help(kHelp);
      if (take_option(args, i, "--data", value)) {
        data = value;
      } else if (take_option(args, i, "--store", value)) {
        store_uri = value;
      } else if (take_option(args, i, "--name", value)) {
        name = value;
      } else if (take_option(args, i, "--role", value)) {
        role_text = value;
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a.substr(0, a.find('=')) +
                                    " (see traverse token --help)");
      } else if (action.empty()) {
        action = a;
      } else if (target.empty()) {
        target = a;
      } else {
        throw std::invalid_argument("unexpected argument '" + server::redacted_store(a) + "'");
      }
    }
    if (!store_uri.empty() && !db::is_postgres_store(store_uri))
      throw std::invalid_argument(
          "--store: expected a PostgreSQL URI (postgresql://USER@HOST:PORT/DATABASE), found '" +
          server::redacted_store(store_uri) + "'");
    if (action != "create" && action != "list" && action != "revoke")
      throw std::invalid_argument("expected create, list or revoke (see traverse token --help)");
    if (action == "create") {
      if (name.empty()) throw std::invalid_argument("create: --name NAME is required");
      if (!db::role_from(role_text))
        throw std::invalid_argument("create: --role: expected device, reader or admin, found '" +
                                    role_text + "'");
    }
    if (action == "revoke" && target.empty())
      throw std::invalid_argument("revoke: expected the token's ID or NAME");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "traverse token: %s\n", e.what());
    return kExitBadInput;
  }
  // Only `create` may start a data directory (tokens made before the first `serve`); listing or
  // revoking in a mistyped one must not create an empty store and report it empty.
  if (store_uri.empty() && action != "create" && !db::sqlite_store_exists(data)) {
    std::fprintf(stderr,
                 "traverse token: %s: no Traverse data directory (no traverse.gpkg in it); check "
                 "--data or TRAVERSE_DATA_DIR\n",
                 data.c_str());
    return kExitBadInput;
  }
  std::unique_ptr<db::Store> store;
  try {
    store = store_uri.empty() ? db::open_sqlite_store(data) : db::open_store(store_uri);
  } catch (const std::exception& e) {
    // The PostgreSQL store's messages name its URI redacted already.
    std::fprintf(stderr, "traverse token: cannot open '%s': %s\n",
                 store_uri.empty() ? data.c_str() : server::redacted_store(store_uri).c_str(),
                 e.what());
    return kExitFailure;
  }
  if (action == "create") {
    // Names stay unique, revoked tokens' too, so a name in the request log means one token.
    for (const auto& t : store->tokens())
      if (t.name == name) {
        std::fprintf(stderr,
                     "traverse token: a token named '%s' %s (id %s); names are not reused, "
                     "choose another\n",
                     name.c_str(), t.revoked ? "was revoked" : "exists", t.id.c_str());
        return kExitBadInput;
      }
    const std::string token = server::new_token();
    const db::TokenRecord rec = store->create_token(token, name, *db::role_from(role_text));
    std::printf("created %s token '%s' (id %s); it is shown only now:\n%s\n",
                std::string(db::to_string(rec.role)).c_str(), rec.name.c_str(), rec.id.c_str(),
                token.c_str());
    return kExitOk;
  }
  if (action == "list") {
    std::printf("%-14s %-24s %-7s %-25s %s\n", "ID", "NAME", "ROLE", "CREATED", "STATE");
    for (const auto& t : store->tokens())
      std::printf("%-14s %-24s %-7s %-25s %s\n", t.id.c_str(), t.name.c_str(),
                  std::string(db::to_string(t.role)).c_str(), t.created_at.c_str(),
                  t.revoked ? "revoked" : "active");
    return kExitOk;
  }
  if (!store->revoke_token(target)) {
    std::fprintf(stderr, "traverse token: no active token with id or name '%s'\n", target.c_str());
    return kExitBadInput;
  }
  std::printf("revoked %s\n", target.c_str());
  return kExitOk;
}

}  // namespace traverse::cli
