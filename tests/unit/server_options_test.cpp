// `traverse serve` settings: command line over environment over config file over defaults, and
// an error that names the option, variable or file line and what was expected.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "server/options.hpp"

namespace traverse::server {
namespace {

std::string error_of(const std::vector<std::string>& args) {
  try {
    parse_serve_options(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

struct ServeOptions : ::testing::Test {
  std::filesystem::path dir;
  void SetUp() override {
    for (const char* v : {"TRAVERSE_CONFIG", "TRAVERSE_DATA_DIR", "TRAVERSE_WORKERS",
                          "TRAVERSE_LISTEN", "TRAVERSE_RESPONSE_CACHE_MB", "TRAVERSE_WFS_CRS",
                          "TRAVERSE_STORE", "TRAVERSE_JOB_LEASE_S"})
      ::unsetenv(v);
    dir =
        std::filesystem::temp_directory_path() / ("traverse-options-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
  }
  void TearDown() override {
    ::unsetenv("TRAVERSE_WORKERS");
    std::filesystem::remove_all(dir);
  }
};

TEST_F(ServeOptions, CommandLineOverEnvironmentOverConfigFile) {
  std::ofstream(dir / "traverse.conf") << "# a comment\nworkers = 3\nresponse-cache-mb = 8\n"
                                       << "listen = 0.0.0.0:9000  # trailing comment\n";
  const std::vector<std::string> data = {"--data", dir.string()};
  auto o = parse_serve_options(data);
  EXPECT_EQ(o.workers, 3);
  EXPECT_EQ(o.response_cache_mb, 8);
  EXPECT_EQ(o.listen, "0.0.0.0:9000");
  EXPECT_EQ(o.config_file, (dir / "traverse.conf").string());
  ::setenv("TRAVERSE_WORKERS", "5", 1);
  EXPECT_EQ(parse_serve_options(data).workers, 5);
  o = parse_serve_options({"--data", dir.string(), "--workers=7"});
  EXPECT_EQ(o.workers, 7);
  EXPECT_EQ(o.push_idle_s, 120);  // untouched: the default
}

TEST_F(ServeOptions, CountsAndPortsAreWholeNumbers) {
  EXPECT_EQ(error_of({"--workers", "2.5"}),
            "--workers: expected a whole number between 1 and 256, found '2.5'");
  EXPECT_EQ(error_of({"--http-threads", "0"}),
            "--http-threads: expected a whole number between 1 and 256, found '0'");
  EXPECT_EQ(error_of({"--listen", "127.0.0.1:99999"}),
            "--listen port: expected a whole number between 0 and 65535, found '99999'");
  EXPECT_EQ(error_of({"--push-idle-s", "soon"}),
            "--push-idle-s: expected a number between 1 and 86400, found 'soon'");
  EXPECT_EQ(parse_serve_options({"--request-timeout-s", "2.5"}).request_timeout_s, 2.5);
}

TEST_F(ServeOptions, ErrorsNameTheVariableOrTheFileLine) {
  ::setenv("TRAVERSE_WORKERS", "many", 1);
  EXPECT_EQ(error_of({"--data", dir.string()}),
            "TRAVERSE_WORKERS: expected a whole number between 1 and 256, found 'many'");
  ::unsetenv("TRAVERSE_WORKERS");
  std::ofstream(dir / "bad.conf") << "workers = 2\n\nlisten\n";
  const std::string conf = (dir / "bad.conf").string();
  EXPECT_EQ(error_of({"--config", conf}), conf + ":3: expected name = value, found 'listen'");
  EXPECT_EQ(error_of({"--bogus"}), "unknown option --bogus (see traverse serve --help)");
  EXPECT_EQ(error_of({"--workers"}), "--workers: missing value");
}

TEST_F(ServeOptions, EveryWfsCrsIsOneTheWfsCanOffer) {
  const auto o = parse_serve_options({"--wfs-crs",
                                      "EPSG:25832, urn:ogc:def:crs:EPSG::2056,utm,"
                                      "http://www.opengis.net/def/crs/EPSG/0/3857"});
  EXPECT_EQ(o.wfs_crs, (std::vector<std::string>{"EPSG:25832", "urn:ogc:def:crs:EPSG::2056", "utm",
                                                 "http://www.opengis.net/def/crs/EPSG/0/3857"}));
  EXPECT_EQ(error_of({"--wfs-crs", "EPSG:2056,LV95"}),
            "--wfs-crs: 'LV95' is not a CRS the WFS can name; expected EPSG:CODE (or its URN or "
            "http://www.opengis.net/def/crs/EPSG/0/CODE form) or UTM");
  EXPECT_EQ(error_of({"--wfs-crs", "EPSG:2056,,UTM"}),
            "--wfs-crs: expected CRSs separated by commas (EPSG:2056,UTM), found an empty entry in "
            "'EPSG:2056,,UTM'");
  // Known to PROJ, or not; and a CRS features can be given in (geocentric ones cannot).
  const std::string unknown = error_of({"--wfs-crs", "EPSG:999999"});
  EXPECT_EQ(unknown.rfind("--wfs-crs: ", 0), 0u) << unknown;
  EXPECT_NE(unknown.find("EPSG:999999"), std::string::npos) << unknown;
  const std::string geocentric = error_of({"--wfs-crs", "EPSG:4978"});
  EXPECT_NE(geocentric.find("EPSG:4978"), std::string::npos) << geocentric;
  ::setenv("TRAVERSE_WFS_CRS", "EPSG:4326,bogus", 1);
  EXPECT_EQ(error_of({}).rfind("TRAVERSE_WFS_CRS: 'bogus' is not a CRS", 0), 0u);
  ::unsetenv("TRAVERSE_WFS_CRS");
}

// --store takes a PostgreSQL URI from any of the three places; a value that is not one is refused
// without showing its password.
TEST_F(ServeOptions, StoreIsAPostgresUriWhosePasswordIsNeverShown) {
  EXPECT_EQ(parse_serve_options({}).store, "");  // the GeoPackage in the data directory
  const std::string uri = "postgresql://traverse:s3cret@db.example:5432/traverse";
  EXPECT_EQ(parse_serve_options({"--store", uri}).store, uri);
  ::setenv("TRAVERSE_STORE", "postgres://a@b/c", 1);
  EXPECT_EQ(parse_serve_options({}).store, "postgres://a@b/c");
  EXPECT_EQ(parse_serve_options({"--store=" + uri}).store, uri);  // the command line wins
  ::unsetenv("TRAVERSE_STORE");
  std::ofstream(dir / "traverse.conf") << "store = " << uri << "\njob-lease-s = 4\n";
  const auto o = parse_serve_options({"--data", dir.string()});
  EXPECT_EQ(o.store, uri);
  EXPECT_EQ(o.job_lease_s, 4);

  const std::string refused =
      "--store: expected a PostgreSQL URI (postgresql://USER@HOST:PORT/DATABASE), found '";
  for (const auto& [value, shown] :
       {std::pair<std::string, std::string>{"mysql://traverse:s3cret@db/traverse",
                                            "mysql://traverse:***@db/traverse"},
        {"host=db password=s3cret", "host=db password=***"}})
    EXPECT_EQ(error_of({"--store", value}), refused + shown + "'");
  EXPECT_EQ(error_of({"--stor=" + uri}), "unknown option --stor (see traverse serve --help)");
  EXPECT_EQ(error_of({uri}),
            "unexpected argument 'postgresql://traverse:***@db.example:5432/traverse'");
  std::ofstream(dir / "traverse.conf") << "store " << uri << "\n";
  EXPECT_EQ(error_of({"--data", dir.string()}).find("s3cret"), std::string::npos);
  EXPECT_EQ(error_of({"--job-lease-s", "0"}),
            "--job-lease-s: expected a number between 1 and 3600, found '0'");
}

TEST(ServeHelp, NamesEveryOption) {
  const std::string help = kServeHelp;
  for (const char* o : {"--data", "--store", "--job-lease-s", "--listen", "--public-read",
                        "--max-upload-mb", "--workers", "--public-url", "--push-idle-s",
                        "--http-threads", "--response-cache-mb", "--request-timeout-s", "--wfs-crs",
                        "--basemap-url", "--web-dir", "--config", "--demo", "--help"})
    EXPECT_NE(help.find(o), std::string::npos) << o;
  EXPECT_NE(help.find("response-cache-mb,"), std::string::npos);  // among the config names
}

}  // namespace
}  // namespace traverse::server
