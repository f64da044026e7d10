// `traverse serve` settings from the command line, TRAVERSE_* variables and a config file.
#include "server/options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <stdexcept>

#include "base/ascii.hpp"
#include "base/number.hpp"
#include "db/postgres/connection.hpp"
#include "server/crs_offer.hpp"

namespace traverse::server {

const char* const kServeHelp = R"(usage: traverse serve [options]
Runs the Traverse server: devices upload raw sensor sessions (native JSON, GetSensorData logs,
Sensor Logger zip or JSON exports, Sensor Logger HTTP Push); each upload is stored byte for byte
first, then reconstructed by a pool of workers and stored as features in DATA/traverse.gpkg
(a GeoPackage: open it in QGIS or ogrinfo). The review page at /, REST API under /api/v1
(OpenAPI at /api/v1/openapi.json), /healthz, /metrics (Prometheus).
options (environment variable in brackets; a config file may set the same names):
  --data DIR          data directory (default ./traverse-data) [TRAVERSE_DATA_DIR]
  --store URI         keep sessions, features, uploads and tokens in a PostgreSQL/PostGIS
                      database instead of DATA/traverse.gpkg: a libpq URI,
                      postgresql://USER[:PASSWORD]@HOST[:PORT]/DATABASE[?PARAM=VALUE…]
                      (postgres:// too; the password may come from PGPASSWORD or ~/.pgpass
                      instead, and is never logged). Several servers may share one database.
                      An empty database gets the schema on the first start. The data
                      directory still holds traverse.conf [TRAVERSE_STORE]
  --job-lease-s S     with --store: a job a server claimed but stopped renewing (it died) is
                      claimed by another server after S seconds (default 30)
                      [TRAVERSE_JOB_LEASE_S]
  --listen HOST:PORT  address to listen on (default 127.0.0.1:8080; port 0 picks a free one,
                      printed on start) [TRAVERSE_LISTEN]
  --public-read       reads need no token [TRAVERSE_PUBLIC_READ=1]
  --max-upload-mb N   largest upload accepted, in MB (default 256) [TRAVERSE_MAX_UPLOAD_MB]
  --workers N         reconstruction workers (default: one per core) [TRAVERSE_WORKERS]
  --public-url URL    the URL clients use to reach this server, for links (default
                      http://HOST:PORT) [TRAVERSE_PUBLIC_URL]
  --push-idle-s S     a live Sensor Logger push session with no message for S seconds is
                      finished and post-processed (default 120) [TRAVERSE_PUSH_IDLE_S]
  --http-threads N    threads reading and writing HTTP; queries, uploads and files are answered
                      by worker lanes beside them (default: one per core)
                      [TRAVERSE_HTTP_THREADS]
  --body-memory-mb N  request bodies held at once, all clients together (default: twice
                      --max-upload-mb, at least 512); beyond it, 503 with Retry-After
                      [TRAVERSE_BODY_MEMORY_MB]
  --max-connections N  connections open at once (default 4096); a new one beyond is answered
                      503 and closed [TRAVERSE_MAX_CONNECTIONS]
  --response-cache-mb N  memory for WFS / OGC API answers kept until the store next changes
                      (default 64; 0 turns it off) [TRAVERSE_RESPONSE_CACHE_MB]
  --request-timeout-s S  a client that takes longer than S seconds to send its headers, or
                      pauses for longer than S seconds while sending its body, or sends its
                      body slower than 4 kB/s on average once S seconds have passed, is answered
                      408 and dropped (default 60) [TRAVERSE_REQUEST_TIMEOUT_S]
  --query-timeout-s S  a WFS or OGC API feature query still running after S seconds is
                      stopped and answered 503 with Retry-After, naming the limit (default 20)
                      [TRAVERSE_QUERY_TIMEOUT_S]
  --wfs-crs LIST      the CRSs the WFS offers, comma-separated EPSG codes or UTM (the zone of
                      the data) (default EPSG:4326,EPSG:3857,EPSG:2056,UTM) [TRAVERSE_WFS_CRS]
  --basemap-url URL   the review page's base map: an XYZ tile URL template with {z}, {x}
                      and {y} (default none: a plain background that works offline)
                      [TRAVERSE_BASEMAP_URL]
  --web-dir DIR       the review page's built files (default: the build's web-dist, else
                      web-dist beside the executable) [TRAVERSE_WEB_DIR]
  --config FILE       settings file, one "name = value" a line, '#' comments, names as the
                      options without dashes (data, store, job-lease-s, listen, public-read,
                      max-upload-mb,
                      workers, public-url, push-idle-s, http-threads, body-memory-mb,
                      max-connections, response-cache-mb, request-timeout-s,
                      query-timeout-s, wfs-crs, basemap-url, web-dir) [TRAVERSE_CONFIG];
                      default DATA/traverse.conf when it exists
  --demo              on first start, create an admin token and print it, and load one
                      simulated walk (what `make run` does; command line only)
  -h, --help          this text
Tokens: `traverse token create --data DIR --name NAME --role device|reader|admin`. Reads need
a reader (or admin) token unless --public-read: "Authorization: Bearer TOKEN", or HTTP Basic
with any user name and the token as password (QGIS, GDAL), or ?token=TOKEN (never written
into a link or the log: a script following `next` links adds it again). Uploads need a
device (or admin) token. SIGTERM or Ctrl-C: in-flight requests and jobs finish, then it exits.
)";

namespace {

std::string shown(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A number in [lo, hi]; a whole one where a count or a port is meant.
double number(const std::string& where, const std::string& text, double lo, double hi,
              bool whole = false) {
  const double v = base::parse_double_stod(text).value_or(std::nan(""));
  if (!(v >= lo && v <= hi) || (whole && v != std::floor(v)))
    throw std::invalid_argument(where + ": expected " + (whole ? "a whole number" : "a number") +
                                " between " + shown(lo) + " and " + shown(hi) + ", found '" + text +
                                "'");
  return v;
}

bool truth(const std::string& where, const std::string& text) {
  if (text == "1" || text == "true" || text == "yes" || text == "on") return true;
  if (text == "0" || text == "false" || text == "no" || text == "off" || text.empty()) return false;
  throw std::invalid_argument(where + ": expected true or false, found '" + text + "'");
}

void apply(ServerOptions& o, const std::string& name, const std::string& value,
           const std::string& where) {
  if (name == "data") {
    if (value.empty()) throw std::invalid_argument(where + ": expected a directory");
    o.data_dir = value;
  } else if (name == "store") {
    // Only the redacted form may be shown: the value may carry a password.
    if (!db::pg::is_postgres_uri(value))
      throw std::invalid_argument(where +
                                  ": expected a PostgreSQL URI (postgresql://USER@HOST:PORT/"
                                  "DATABASE), found '" +
                                  redacted_store(value) + "'");
    o.store = value;
  } else if (name == "job-lease-s") {
    o.job_lease_s = number(where, value, 1, 3600);
  } else if (name == "listen") {
    std::string h;
    unsigned short p;
    split_listen(value, h, p);
    o.listen = value;
  } else if (name == "public-read") {
    o.public_read = truth(where, value);
  } else if (name == "max-upload-mb") {
    o.max_upload_mb = number(where, value, 0.001, 1 << 20);
  } else if (name == "workers") {
    o.workers = static_cast<int>(number(where, value, 1, 256, true));
  } else if (name == "public-url") {
    if (value.rfind("http://", 0) != 0 && value.rfind("https://", 0) != 0)
      throw std::invalid_argument(where + ": expected an http:// or https:// URL, found '" + value +
                                  "'");
    o.public_url = value;
    while (!o.public_url.empty() && o.public_url.back() == '/') o.public_url.pop_back();
  } else if (name == "push-idle-s") {
    o.push_idle_s = number(where, value, 1, 86400);
  } else if (name == "response-cache-mb") {
    o.response_cache_mb = number(where, value, 0, 1 << 16);
  } else if (name == "request-timeout-s") {
    o.request_timeout_s = number(where, value, 0.1, 3600);
  } else if (name == "max-connections") {
    o.max_connections = static_cast<int>(number(where, value, 1, 1 << 20, true));
  } else if (name == "body-memory-mb") {
    o.body_memory_mb = number(where, value, 1, 1 << 20);
  } else if (name == "query-timeout-s") {
    o.query_timeout_s = number(where, value, 0.001, 3600);
  } else if (name == "http-threads") {
    o.http_threads = static_cast<int>(number(where, value, 1, 256, true));
  } else if (name == "wfs-crs") {
    o.wfs_crs.clear();
    for (std::size_t at = 0; at <= value.size();) {
      const auto comma = std::min(value.find(',', at), value.size());
      const std::string crs(
          base::trim(std::string_view(value).substr(at, comma - at), base::kSpaceTab));
      if (crs.empty())
        throw std::invalid_argument(where + ": expected CRSs separated by commas (EPSG:2056,UTM)" +
                                    ", found an empty entry in '" + value + "'");
      try {
        check_configured_crs(crs);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + ": " + e.what());
      }
      o.wfs_crs.push_back(crs);
      at = comma + 1;
    }
  } else if (name == "basemap-url") {
    if (!value.empty() &&
        ((value.rfind("http://", 0) != 0 && value.rfind("https://", 0) != 0) ||
         value.find("{z}") == std::string::npos || value.find("{x}") == std::string::npos ||
         value.find("{y}") == std::string::npos))
      throw std::invalid_argument(where +
                                  ": expected an http(s) tile URL template with {z}, {x} and {y}"
                                  " (https://tiles.example.org/{z}/{x}/{y}.png), found '" +
                                  value + "'");
    o.basemap_url = value;
  } else if (name == "web-dir") {
    if (value.empty()) throw std::invalid_argument(where + ": expected a directory");
    o.web_dir = value;
  } else {
    throw std::invalid_argument(where + ": unknown setting '" + name + "'");
  }
}

// What the command line sets (name → value), and the config file it names.
struct CommandLine {
  std::map<std::string, std::string> settings;
  std::string config;
};

CommandLine read_command_line(const std::vector<std::string>& args) {
  static const char* names[] = {
      "data",           "store",           "job-lease-s",       "listen",          "public-read",
      "max-upload-mb",  "workers",         "public-url",        "push-idle-s",     "http-threads",
      "body-memory-mb", "max-connections", "request-timeout-s", "query-timeout-s", "wfs-crs",
      "basemap-url",    "web-dir",         "response-cache-mb", "config"};
  CommandLine cl;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    // A misplaced or misspelt store URI may carry a password: only its redacted form is shown.
    if (a.rfind("--", 0) != 0)
      throw std::invalid_argument("unexpected argument '" + redacted_store(a) + "'");
    std::string name = a.substr(2), value;
    const auto eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    bool known = false;
    for (const char* n : names) known = known || name == n;
    if (!known)
      throw std::invalid_argument("unknown option --" + name + " (see traverse serve --help)");
    if (name == "public-read") {
      if (eq == std::string::npos) value = "true";
    } else if (eq == std::string::npos) {
      if (i + 1 >= args.size()) throw std::invalid_argument("--" + name + ": missing value");
      value = args[++i];
    }
    if (name == "config")
      cl.config = value;
    else
      cl.settings[name] = value;
  }
  return cl;
}

// A variable's value, nullptr when it is unset or empty.
const char* env(const char* n) {
  const char* v = std::getenv(n);
  return v && *v ? v : nullptr;
}

// The config file: --config, else TRAVERSE_CONFIG, else DATA_DIR/traverse.conf when it exists
// (the data directory as the command line, the environment or the default names it); "" for
// none.
std::string config_path(const CommandLine& cli, const std::string& default_data_dir) {
  std::string config = cli.config;
  if (config.empty())
    if (const char* c = env("TRAVERSE_CONFIG")) config = c;
  const auto data = cli.settings.find("data");
  std::string data_dir = data != cli.settings.end() ? data->second : "";
  if (data_dir.empty())
    if (const char* d = env("TRAVERSE_DATA_DIR")) data_dir = d;
  if (data_dir.empty()) data_dir = default_data_dir;
  if (config.empty() && std::filesystem::exists(std::filesystem::path(data_dir) / "traverse.conf"))
    config = (std::filesystem::path(data_dir) / "traverse.conf").string();
  return config;
}

// name → (value, where it was set: a file line, a variable or an option).
using Settings = std::map<std::string, std::pair<std::string, std::string>>;

// "name = value" lines, '#' comments.
void read_config_file(const std::string& config, Settings& settings) {
  std::ifstream in(config);
  if (!in) throw std::invalid_argument("--config: cannot read '" + config + "'");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = std::string(base::trim(line, base::kLineSpace));
    if (line.empty()) continue;
    const auto eq = line.find('=');
    const std::string where = config + ":" + std::to_string(n);
    if (eq == std::string::npos)
      throw std::invalid_argument(where + ": expected name = value, found '" +
                                  redacted_store(line) + "'");
    const std::string_view sv(line);
    settings[std::string(base::trim(sv.substr(0, eq), base::kLineSpace))] = {
        std::string(base::trim(sv.substr(eq + 1), base::kLineSpace)), where};
  }
}

// The TRAVERSE_* variable of each setting.
constexpr std::pair<const char*, const char*> kVariables[] = {
    {"data", "TRAVERSE_DATA_DIR"},
    {"store", "TRAVERSE_STORE"},
    {"job-lease-s", "TRAVERSE_JOB_LEASE_S"},
    {"listen", "TRAVERSE_LISTEN"},
    {"public-read", "TRAVERSE_PUBLIC_READ"},
    {"max-upload-mb", "TRAVERSE_MAX_UPLOAD_MB"},
    {"workers", "TRAVERSE_WORKERS"},
    {"public-url", "TRAVERSE_PUBLIC_URL"},
    {"push-idle-s", "TRAVERSE_PUSH_IDLE_S"},
    {"http-threads", "TRAVERSE_HTTP_THREADS"},
    {"body-memory-mb", "TRAVERSE_BODY_MEMORY_MB"},
    {"max-connections", "TRAVERSE_MAX_CONNECTIONS"},
    {"request-timeout-s", "TRAVERSE_REQUEST_TIMEOUT_S"},
    {"query-timeout-s", "TRAVERSE_QUERY_TIMEOUT_S"},
    {"response-cache-mb", "TRAVERSE_RESPONSE_CACHE_MB"},
    {"wfs-crs", "TRAVERSE_WFS_CRS"},
    {"basemap-url", "TRAVERSE_BASEMAP_URL"},
    {"web-dir", "TRAVERSE_WEB_DIR"}};

}  // namespace

std::string redacted_store(const std::string& value) {
  // pg::redacted knows PostgreSQL's URIs and key=value strings; this any scheme's
  // user:password@, wherever in the text.
  static const std::regex userinfo(R"(([A-Za-z][A-Za-z0-9+.-]*://[^:/@?\s]*):[^@/?\s]*@)");
  return std::regex_replace(db::pg::redacted(value), userinfo, "$1:***@");
}

void split_listen(const std::string& listen, std::string& host, unsigned short& port) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("--listen: expected HOST:PORT, found '" + listen + "'");
  host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  port = static_cast<unsigned short>(
      number("--listen port", listen.substr(colon + 1), 0, 65535, true));
}

ServerOptions parse_serve_options(const std::vector<std::string>& args) {
  const CommandLine cli = read_command_line(args);
  ServerOptions o;
  // Lowest priority first: defaults, config file, environment, command line.
  Settings settings;
  const std::string config = config_path(cli, o.data_dir);
  if (!config.empty()) {
    read_config_file(config, settings);
    o.config_file = config;
  }
  for (const auto& [name, var] : kVariables)
    if (const char* v = env(var)) settings[name] = {v, var};
  for (const auto& [name, value] : cli.settings) settings[name] = {value, "--" + name};
  for (const auto& [name, vw] : settings) apply(o, name, vw.first, vw.second);
  return o;
}

}  // namespace traverse::server
