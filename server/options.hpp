#pragma once
// How `traverse serve` is set up: command line, then environment, then a config file, then the
// defaults (the first that gives a setting wins).
#include <string>
#include <vector>

#include "server/crs_offer.hpp"

namespace traverse::server {

struct ServerOptions {
  std::string data_dir = "./traverse-data";
  // A PostgreSQL URI (db/store.hpp: open_store); "" = the GeoPackage DATA_DIR/traverse.gpkg.
  // May hold a password: shown only through db::pg::redacted.
  std::string store;
  // PostgreSQL: how long a claimed job stays another instance's to take after its process last
  // renewed it (db::PgStoreOptions::job_lease_s).
  double job_lease_s = 30;
  std::string listen = "127.0.0.1:8080";
  bool public_read = false;
  double max_upload_mb = 256;
  int workers = 0;                // 0: one per core
  std::string public_url;         // the URL clients reach the server at (links, capabilities)
  double push_idle_s = 120;       // a live push session with no message for this long is finished
  int http_threads = 0;           // 0: one per core (I/O only; the lanes answer)
  double body_memory_mb = 0;      // bodies in flight, all together; 0: max(2 × upload, 512)
  int max_connections = 4096;     // open at once; beyond, 503 and close
  double request_timeout_s = 60;  // a client that stalls this long while sending is dropped
  double query_timeout_s = 20;    // a feature query stops (503) past this (kDefaultQueryTimeoutS)
  std::string config_file;        // where the settings came from, for the log
  double response_cache_mb = 64;  // WFS / OGC API answers kept until the store changes (0: off)
  // The CRSs the WFS offers (SRSNAME, BBOX): EPSG codes, or "UTM" for the zone of each feature
  // type's extent centre (server/crs_offer.hpp).
  std::vector<std::string> wfs_crs = default_wfs_crs();
  // The review page: an XYZ tile URL template for its base map ("" = a plain background, which
  // works offline), and the directory of its built files ("" = default_web_dir()).
  std::string basemap_url;
  std::string web_dir;
};

// Parses `serve` arguments (and TRAVERSE_* variables, and the config file named by --config or
// TRAVERSE_CONFIG, else DATA_DIR/traverse.conf when present). Throws std::invalid_argument with a
// message naming the option, variable or file line.
ServerOptions parse_serve_options(const std::vector<std::string>& args);

// "host:port" → parts; throws std::invalid_argument.
void split_listen(const std::string& listen, std::string& host, unsigned short& port);

// A --store value as messages and logs may show it: any password in it replaced by "***",
// whatever the value (a mistyped scheme too).
std::string redacted_store(const std::string& value);

extern const char* const kServeHelp;

}  // namespace traverse::server
