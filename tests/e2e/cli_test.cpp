// End to end: the real `traverse` executable on simulated walks with known truth, on bad input,
// and on the real recordings in ../shared/data when they are there.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "api/zip_reader.hpp"
#include "geo/local_tangent_plane.hpp"
#include "tests/data_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("traverse-e2e-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Outcome run(const std::string& args) {
  static int n = 0;
  const fs::path err = scratch() / ("stderr-" + std::to_string(++n));
  const std::string cmd = std::string(TRAVERSE_BIN) + " " + args + " 2>" + err.string();
  Outcome r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[65536];
  std::size_t k;
  while ((k = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, k);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = slurp(err);
  return r;
}

struct Walk {
  json geojson, truth;
};

// Simulates a scenario and reconstructs it; the GeoJSON and the truth, parsed.
Walk simulate_and_reconstruct(const std::string& scenario, const std::string& extra = "") {
  const fs::path s = scratch() / (scenario + ".session.json");
  const fs::path t = scratch() / (scenario + ".truth.json");
  const fs::path g = scratch() / (scenario + std::to_string(extra.size()) + ".geojson");
  const Outcome sim = run("simulate " + scenario + " -o " + s.string() + " --truth " + t.string());
  EXPECT_EQ(sim.status, 0) << sim.err;
  const Outcome rec = run("reconstruct " + s.string() + " -q -o " + g.string() + " " + extra);
  EXPECT_EQ(rec.status, 0) << rec.err;
  return {json::parse(slurp(g)), json::parse(slurp(t))};
}

std::vector<const json*> points(const json& fc) {
  std::vector<const json*> p;
  for (const auto& f : fc["features"])
    if (f["geometry"]["type"] == "Point") p.push_back(&f);
  return p;
}

const json& line(const json& fc) {
  for (const auto& f : fc["features"])
    if (f["geometry"]["type"] == "LineString") return f;
  static const json none;
  return none;
}

// Horizontal errors of the reconstructed steps against the true steps (matched by time).
std::vector<double> step_errors(const Walk& w) {
  const auto& ts = w.truth["steps"];
  const auto& tt = ts["t"];
  traverse::geo::LocalTangentPlane ltp(w.truth["lat0"], w.truth["lon0"], w.truth["h0"]);
  std::vector<double> errs;
  std::size_t j = 0;
  for (const json* f : points(w.geojson)) {
    const double t = (*f)["properties"]["t"];
    while (j + 1 < tt.size() &&
           std::abs(tt[j + 1].get<double>() - t) < std::abs(tt[j].get<double>() - t))
      ++j;
    const auto& c = (*f)["geometry"]["coordinates"];
    const auto enu = ltp.to_local(c[1], c[0], w.truth["h0"]);
    errs.push_back(
        std::hypot(enu.e_m - ts["e_m"][j].get<double>(), enu.n_m - ts["n_m"][j].get<double>()));
  }
  return errs;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[static_cast<std::size_t>(p / 100.0 * (v.size() - 1))];
}

}  // namespace

TEST(Cli, HelpAnswersEveryCommand) {
  const Outcome top = run("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("reconstruct"), std::string::npos);
  EXPECT_NE(top.out.find("simulate"), std::string::npos);
  const Outcome rec = run("reconstruct --help");
  EXPECT_EQ(rec.status, 0);
  EXPECT_NE(rec.out.find("--crs"), std::string::npos);
  const Outcome sim = run("simulate --help");
  EXPECT_EQ(sim.status, 0);
  EXPECT_NE(sim.out.find("disturbed-street"), std::string::npos);
  EXPECT_EQ(run("frobnicate").status, 2);
}

TEST(Cli, LoopIsReconstructedAsOnePointPerStepAndOneLine) {
  const Walk w = simulate_and_reconstruct("loop");
  const auto pts = points(w.geojson);
  const json& l = line(w.geojson);
  ASSERT_FALSE(l.is_null());
  EXPECT_EQ(w.geojson["type"], "FeatureCollection");
  EXPECT_EQ(w.geojson["features"].size(), pts.size() + 1);  // nothing else
  const auto& props = l["properties"];
  EXPECT_EQ(props["steps"].get<std::size_t>(), pts.size());
  EXPECT_EQ(l["geometry"]["coordinates"].size(), pts.size() + 1);  // the start included
  // Every step point carries the documented properties.
  for (const char* k : {"t", "time", "index", "length_m", "frequency_hz", "azimuth_deg",
                        "azimuth_source", "disturbed", "sigma_e_m", "sigma_n_m", "rho_en",
                        "altitude_m", "altitude_datum", "vertical_mode", "floor"})
    EXPECT_TRUE((*pts[10])["properties"].contains(k)) << k;
  // A flat block: the altitude (Z) stays at the start's, which is absolute (its control point
  // has a height), level.
  int level = 0;
  const double h0 = w.truth["h0"];
  for (const json* p : pts) {
    ASSERT_EQ((*p)["geometry"]["coordinates"].size(), 3u);
    EXPECT_LT(std::abs((*p)["geometry"]["coordinates"][2].get<double>() - h0), 1.0);
    level += (*p)["properties"]["vertical_mode"] == "level";
  }
  EXPECT_GT(level, 0.95 * static_cast<double>(pts.size()));
  // The true walk has as many steps (±1 %) and the trajectory follows it.
  const double true_steps = static_cast<double>(w.truth["steps"]["t"].size());
  EXPECT_NEAR(static_cast<double>(pts.size()), true_steps, 0.01 * true_steps);
  const auto errs = step_errors(w);
  EXPECT_LT(percentile(errs, 95), 6.0);
  EXPECT_NEAR(props["distance_m"].get<double>(), w.truth["distance_m"].get<double>(),
              0.05 * w.truth["distance_m"].get<double>());
  // What was calibrated is reported.
  EXPECT_EQ(props["calibration"]["gyro_bias"]["source"], "still period");
  EXPECT_NE(props["calibration"]["magnetometer"]["method"], "none");
  EXPECT_EQ(props["calibration"]["magnetometer"]["bent_field"], false);  // the Earth's field
  EXPECT_EQ(props["calibration"]["declination"]["source"], "wmm");
  EXPECT_EQ(props["start"]["kind"], "control_point");
}

TEST(Cli, StraightWalkStartsAtTheFirstTrustedFix) {
  const Walk w = simulate_and_reconstruct("straight");
  // Every fix is reported with its verdict, none dropped.
  const json& gnss = line(w.geojson)["properties"]["calibration"]["gnss"];
  ASSERT_TRUE(gnss["fixes"].is_array());
  int accepted = 0;
  for (const auto& f : gnss["fixes"]) {
    EXPECT_TRUE(f.contains("reason") && f.contains("h_acc_m") && f.contains("lat"));
    accepted += f["accepted"].get<bool>();
  }
  EXPECT_GT(gnss["fixes"].size(), 100u);
  EXPECT_EQ(accepted, gnss["accepted"].get<int>());
  EXPECT_EQ(line(w.geojson)["properties"]["start"]["kind"], "gnss");
  const auto errs = step_errors(w);
  EXPECT_LT(percentile(errs, 95), 8.0);  // the start fix's own error dominates
}

TEST(Cli, StandingStillMovesNothing) {
  const Walk w = simulate_and_reconstruct("standing");
  EXPECT_TRUE(points(w.geojson).empty());
  const json& l = line(w.geojson);
  EXPECT_EQ(l["properties"]["steps"], 0);
  EXPECT_EQ(l["properties"]["distance_m"], 0.0);
  EXPECT_EQ(l["geometry"]["coordinates"].size(), 2u);  // a valid LineString at the start
}

TEST(Cli, LongWalkWithIntermittentGnssStaysOnTrack) {
  const Walk w = simulate_and_reconstruct("intermittent-gnss");
  const auto errs = step_errors(w);
  ASSERT_FALSE(errs.empty());
  // 1.5 km without any GNSS update (part 1 of the engine): a drift of about 1 % of the distance.
  EXPECT_LT(percentile(errs, 95), 0.02 * w.truth["distance_m"].get<double>());
}

TEST(Cli, DisturbancesAreFlaggedWhereTheyAre) {
  const Walk w = simulate_and_reconstruct("disturbed-street");
  int flagged = 0, flagged_inside = 0;
  for (const json* f : points(w.geojson)) {
    if (!(*f)["properties"]["disturbed"].get<bool>()) continue;
    ++flagged;
    const double t = (*f)["properties"]["t"];
    for (const auto& iv : w.truth["disturbed"])
      if (t >= iv[0].get<double>() - 3 && t <= iv[1].get<double>() + 3) {
        ++flagged_inside;
        break;
      }
  }
  EXPECT_GT(flagged, 5);
  EXPECT_GE(flagged_inside, 0.8 * flagged);  // flags fall on the true disturbances
  // The gyroscope bridged them: the walking azimuth stays within a few degrees of the truth.
  const auto& ta = w.truth["steps"]["azimuth_deg"];
  const auto pts = points(w.geojson);
  ASSERT_EQ(pts.size(), ta.size());
  double sum = 0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    sum += std::abs(std::remainder(
        (*pts[i])["properties"]["azimuth_deg"].get<double>() - ta[i].get<double>(), 360.0));
  EXPECT_LT(sum / pts.size(), 3.0);
  EXPECT_LT(percentile(step_errors(w), 95), 20.0);  // mostly the start fix's own error
}

TEST(Cli, ProjectedCrsAgreesWithCs2cs) {
  const fs::path s = scratch() / "crs.session.json";
  ASSERT_EQ(run("simulate loop -o " + s.string()).status, 0);
  const Outcome wgs = run("reconstruct " + s.string() + " -q");
  const Outcome lv95 = run("reconstruct " + s.string() + " -q --crs EPSG:2056");
  ASSERT_EQ(wgs.status, 0) << wgs.err;
  ASSERT_EQ(lv95.status, 0) << lv95.err;
  const json a = json::parse(wgs.out), b = json::parse(lv95.out);
  EXPECT_EQ(b["crs"]["properties"]["name"], "urn:ogc:def:crs:EPSG::2056");
  const auto pa = points(a), pb = points(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i : {std::size_t{0}, pa.size() / 2, pa.size() - 1}) {
    const auto& c = (*pa[i])["geometry"]["coordinates"];
    char cmd[256];
    std::snprintf(cmd, sizeof cmd, "echo '%.9f %.9f' | cs2cs -f %%.4f EPSG:4326 EPSG:2056",
                  c[1].get<double>(), c[0].get<double>());
    FILE* p = popen(cmd, "r");
    ASSERT_NE(p, nullptr);
    double x = 0, y = 0;
    ASSERT_EQ(std::fscanf(p, "%lf %lf", &x, &y), 2) << "cs2cs (proj-bin) missing?";
    pclose(p);
    const auto& d = (*pb[i])["geometry"]["coordinates"];
    EXPECT_NEAR(d[0].get<double>(), x, 0.001);
    EXPECT_NEAR(d[1].get<double>(), y, 0.001);
  }
  EXPECT_EQ(run("reconstruct " + s.string() + " -q --crs EPSG:999999").status, 2);
}

TEST(Cli, BadInputExitsTwoWithOneClearLine) {
  const Outcome missing = run("reconstruct /nonexistent/walk.json");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/walk.json"), std::string::npos);

  const fs::path bad = scratch() / "bad.json";
  std::ofstream(bad) << "{\"format\": \"traverse-session/1\",\n \"streams\": {\"accelerometer\": "
                        "{\"t\": [0, 0.01], \"x\": [0, \"a\"], \"y\": [0, 0], \"z\": [9.8, 9.8]}}}";
  const Outcome r = run("reconstruct " + bad.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("streams.accelerometer.x[1]"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;

  const fs::path back = scratch() / "backwards.json";
  std::ofstream(back) << "{\"format\": \"traverse-session/1\", \"streams\": {\"accelerometer\": "
                         "{\"t\": [0, 0.02, 0.01], \"x\": [0, 0, 0], \"y\": [0, 0, 0], "
                         "\"z\": [9.8, 9.8, 9.8]}}}";
  const Outcome b = run("reconstruct " + back.string());
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("accelerometer[2].t"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("time must increase"), std::string::npos) << b.err;

  // Options: an out-of-range or non-finite value is refused before the file is read, and a CRS
  // name PROJ only half matches is not taken for the CRS it half matches.
  const std::string any = "reconstruct " + back.string() + " ";
  for (const auto& [option, says] : std::vector<std::pair<std::string, std::string>>{
           {"--declination nan", "--declination: expected a number, found 'nan'"},
           {"--declination 400", "--declination: expected degrees between -180 and 180"},
           {"--height inf", "--height: expected a number, found 'inf'"},
           {"--storey-height 0", "--storey-height: expected metres between 1.5 and 10"},
           {"--grid-azimuth 400", "--grid-azimuth: expected degrees between -360 and 360"},
           {"--leg-length 1.45", "--leg-length: expected metres between 0.25 and 1.4"},
           {"--height 2.6", "--height: expected metres between 0.5 and 2.5"}}) {
    const Outcome o = run(any + option);
    EXPECT_EQ(o.status, 2) << option;
    EXPECT_NE(o.err.find(says), std::string::npos) << o.err;
  }
}

TEST(Cli, ACrsNameMustBeExact) {
  const fs::path s = scratch() / "crs-name.json";
  ASSERT_EQ(run("simulate straight --seed 2 -o " + s.string()).status, 0);
  const Outcome foo = run("reconstruct " + s.string() + " -q --crs FOO -o /dev/null");
  EXPECT_EQ(foo.status, 2);
  EXPECT_NE(foo.err.find("no CRS has that name"), std::string::npos) << foo.err;
  EXPECT_NE(foo.err.find("Amersfoort"), std::string::npos) << foo.err;
  EXPECT_EQ(run("reconstruct " + s.string() + " -q --crs 'CH1903+ / LV95' -o /dev/null").status, 0);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));  // written, not replaced by a file
}

TEST(Cli, AnUnzippedSensorLoggerExportIsReadAsItsZip) {
  const fs::path zip = scratch() / "export.zip";
  ASSERT_EQ(run("simulate loop --seed 5 --placement hand --as sensorlogger-zip -o " + zip.string())
                .status,
            0);
  const std::string bytes = slurp(zip);
  const traverse::api::ZipReader reader(bytes);
  const fs::path folder = scratch() / "export-unzipped";
  fs::create_directories(folder);
  int csvs = 0;
  for (const auto& e : reader.entries()) {
    if (e.is_directory()) continue;
    std::ofstream(folder / fs::path(e.name).filename(), std::ios::binary) << reader.read(e);
    ++csvs;
  }
  ASSERT_GE(csvs, 5);
  std::ofstream(folder / "README.txt") << "not a CSV: left alone\n";
  const Outcome from_zip = run("reconstruct " + zip.string() + " -q");
  const Outcome from_folder = run("reconstruct " + folder.string());
  ASSERT_EQ(from_zip.status, 0) << from_zip.err;
  ASSERT_EQ(from_folder.status, 0) << from_folder.err;
  // Nothing passed over unsaid: what is not a sensor file is listed, as a zip's would be.
  EXPECT_NE(from_folder.err.find("note: not used: README.txt"), std::string::npos)
      << from_folder.err;
  EXPECT_GT(json::parse(from_zip.out)["features"].size(), 400u);
  EXPECT_EQ(from_folder.out, from_zip.out);  // the same walk, to the byte

  const fs::path empty = scratch() / "no-csv";
  fs::create_directories(empty);
  const Outcome none = run("reconstruct " + empty.string());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("a folder without CSV files"), std::string::npos) << none.err;
  const Outcome one = run("reconstruct " + (folder / "Gyroscope.csv").string());
  EXPECT_EQ(one.status, 2);
  EXPECT_NE(one.err.find("one CSV of a Sensor Logger export"), std::string::npos) << one.err;
}

TEST(Cli, RealGetSensorDataLogIsReconstructed) {
  const auto data = traverse::testing::shared_data_dir();
  if (!data) GTEST_SKIP() << "../shared/data not found (set TRAVERSE_DATA): real-log test skipped";
  const fs::path log = *data / "ipin2023-t3" / "IPIN2023_T3_TrainingTrial22_repetition03.txt";
  if (!fs::exists(log)) GTEST_SKIP() << log << " not found";
  const Outcome r = run("reconstruct " + log.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const json g = json::parse(r.out);
  const json& l = line(g);
  EXPECT_EQ(l["properties"]["start"]["kind"], "control_point");
  EXPECT_GT(l["properties"]["steps"].get<int>(), 100);
  // The museum's field is 40 µT against the Earth's 49: the heading models its shared error.
  EXPECT_EQ(l["properties"]["calibration"]["magnetometer"]["bent_field"], true);
  EXPECT_NE(r.err.find("AHRS"), std::string::npos);  // what was skipped is said
}

TEST(Cli, RealtimeAndPostDecideTheSameSteps) {
  const fs::path s = scratch() / "modes.session.json";
  ASSERT_EQ(run("simulate disturbed-street -o " + s.string()).status, 0);
  const Outcome rt = run("reconstruct " + s.string() + " -q --mode realtime");
  const Outcome post = run("reconstruct " + s.string() + " -q --mode post");
  ASSERT_EQ(rt.status, 0) << rt.err;
  ASSERT_EQ(post.status, 0) << post.err;
  const json a = json::parse(rt.out), b = json::parse(post.out);
  EXPECT_EQ(line(a)["properties"]["mode"], "realtime");
  EXPECT_EQ(line(b)["properties"]["mode"], "post");
  const auto pa = points(a), pb = points(b);
  ASSERT_EQ(pa.size(), pb.size());
  int moved = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ((*pa[i])["properties"]["t"], (*pb[i])["properties"]["t"]);
    EXPECT_EQ((*pa[i])["properties"]["length_m"], (*pb[i])["properties"]["length_m"]);
    moved += (*pa[i])["geometry"] != (*pb[i])["geometry"];
  }
  EXPECT_GT(moved, 0);  // smoothing moved summits
  EXPECT_EQ(run("reconstruct " + s.string() + " --mode sideways").status, 2);
  EXPECT_EQ(run("reconstruct " + s.string() + " --step-model 0.3").status, 2);
}

TEST(Cli, AGivenStepModelIsTheOneUsed) {
  const fs::path s = scratch() / "step-model.session.json";
  ASSERT_EQ(run("simulate floors -o " + s.string()).status, 0);
  const Outcome shorter = run("reconstruct " + s.string() + " -q --step-model 0.2,0.25");
  const Outcome longer = run("reconstruct " + s.string() + " -q --step-model 0.35,0.25");
  ASSERT_EQ(shorter.status, 0) << shorter.err;
  ASSERT_EQ(longer.status, 0) << longer.err;
  const json a = json::parse(shorter.out), b = json::parse(longer.out);
  const json& model = line(a)["properties"]["calibration"]["step_model"];
  EXPECT_DOUBLE_EQ(model["a_m"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(model["b_m_per_hz"].get<double>(), 0.25);
  EXPECT_EQ(model["source"], "subject");
  const auto pa = points(a), pb = points(b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_GT(pa.size(), 50u);
  double sum_a = 0, sum_b = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const double la = (*pa[i])["properties"]["length_m"], lb = (*pb[i])["properties"]["length_m"];
    sum_a += la;
    sum_b += lb;
    // Same steps, each 0.15 m longer on the level (the stairs are normalised, seed §6).
    EXPECT_LE(la, lb + 1e-9) << i;
  }
  EXPECT_GT(sum_b / sum_a, 1.15);
  const std::string any = "reconstruct " + s.string() + " ";
  for (const auto& [option, says] : std::vector<std::pair<std::string, std::string>>{
           {"--step-model 1,1", "the step at 1.8 Hz) must be between 0.2 and 1.5 m, found 1,1"},
           {"--step-model 0.3,x", "--step-model B"},
           {"--format csv", "--format: expected auto, native, getsensordata"}}) {
    const Outcome o = run(any + option);
    EXPECT_EQ(o.status, 2) << option;
    EXPECT_NE(o.err.find(says), std::string::npos) << o.err;
  }
}

TEST(Cli, GridAzimuthIsTakenAndReported) {
  const fs::path s = scratch() / "grid.session.json";
  ASSERT_EQ(run("simulate intermittent-gnss -o " + s.string()).status, 0);
  const Outcome plain = run("reconstruct " + s.string() + " -q");
  const Outcome grid = run("reconstruct " + s.string() + " -q --grid-azimuth 90");
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(grid.status, 0) << grid.err;
  const json a = json::parse(plain.out), b = json::parse(grid.out);
  EXPECT_FALSE(line(a)["properties"]["calibration"].contains("building_grid"));
  const json& g = line(b)["properties"]["calibration"]["building_grid"];
  EXPECT_NEAR(g["azimuth_deg"].get<double>(), 0.0, 1e-9);
  EXPECT_GT(g["aligned_steps"].get<int>(), 500);
  const Outcome bad = run("reconstruct " + s.string() + " --grid-azimuth north");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--grid-azimuth"), std::string::npos) << bad.err;
}

TEST(Cli, WallsLearntFromEarlierWalksBecomeTheGrid) {
  // Three loops round the simulator's block (20° from north), each written as GeoJSON.
  std::string from;
  for (int seed = 1; seed <= 3; ++seed) {
    const fs::path s = scratch() / ("walls" + std::to_string(seed) + ".session.json");
    const fs::path g = scratch() / ("walls" + std::to_string(seed) + ".geojson");
    ASSERT_EQ(run("simulate loop --seed " + std::to_string(seed) + " -o " + s.string()).status, 0);
    ASSERT_EQ(run("reconstruct " + s.string() + " -q -o " + g.string()).status, 0);
    const json walls = line(json::parse(slurp(g)))["properties"]["calibration"]["walls"];
    EXPECT_NEAR(walls["azimuth_deg"].get<double>(), 20.0, 2.0);
    EXPECT_GT(walls["concentration"].get<double>(), 0.9);
    from += " --walls-from " + g.string();
  }
  const fs::path s4 = scratch() / "walls4.session.json";
  ASSERT_EQ(run("simulate loop --seed 4 -o " + s4.string()).status, 0);
  const Outcome learnt = run("reconstruct " + s4.string() + " -q" + from);
  ASSERT_EQ(learnt.status, 0) << learnt.err;
  const json cal = line(json::parse(learnt.out))["properties"]["calibration"];
  EXPECT_EQ(cal["building_grid"]["source"], "learnt");
  EXPECT_EQ(cal["building_grid"]["learnt_from_sessions"], 3);
  EXPECT_NEAR(cal["building_grid"]["azimuth_deg"].get<double>(), 20.0, 1.5);
  // Its own walls, seen without the grid: what the walk alone gives.
  const Outcome alone = run("reconstruct " + s4.string() + " -q");
  ASSERT_EQ(alone.status, 0) << alone.err;
  const json own = line(json::parse(alone.out))["properties"]["calibration"];
  EXPECT_FALSE(own.contains("building_grid"));
  EXPECT_EQ(cal["walls"], own["walls"]);

  // Two walks are not enough: a note, no grid.
  const std::string two = from.substr(0, from.rfind(" --walls-from"));
  const Outcome weak = run("reconstruct " + s4.string() + two);
  ASSERT_EQ(weak.status, 0) << weak.err;
  EXPECT_NE(weak.err.find("too weak for a grid"), std::string::npos) << weak.err;
  EXPECT_FALSE(line(json::parse(weak.out))["properties"]["calibration"].contains("building_grid"));
  // A file without walls is named, with what it lacks.
  const Outcome bad = run("reconstruct " + s4.string() + " --walls-from " + s4.string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("calibration"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(s4.string()), std::string::npos) << bad.err;
  const Outcome both = run("reconstruct " + s4.string() + " --grid-azimuth 20" + from);
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.err.find("one or the other"), std::string::npos) << both.err;
}

TEST(Cli, ANativeSessionCanDeclareItsGyroscopeCompensated) {
  const fs::path s = scratch() / "compensated.session.json";
  ASSERT_EQ(run("simulate straight -o " + s.string()).status, 0);
  // Without its 15 s of standing the walk gives no still period to take the bias from: what
  // the heading filter assumes of it is then what the session declares.
  json session = json::parse(slurp(s));
  for (const char* stream : {"accelerometer", "gyroscope", "magnetometer"}) {
    json& st = session["streams"][stream];
    std::size_t first = 0;
    while (first < st["t"].size() && st["t"][first].get<double>() < 14.5) ++first;
    for (const char* c : {"t", "x", "y", "z"})
      st[c].erase(st[c].begin(), st[c].begin() + static_cast<std::ptrdiff_t>(first));
  }
  const fs::path raw = scratch() / "raw-bias.session.json";
  std::ofstream(raw) << session.dump();
  session["calibration"]["gyro_bias_removed"] = true;
  const fs::path removed = scratch() / "removed-bias.session.json";
  std::ofstream(removed) << session.dump();
  const Outcome a = run("reconstruct " + raw.string() + " -q");
  const Outcome b = run("reconstruct " + removed.string() + " -q");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(line(json::parse(a.out))["properties"]["calibration"]["gyro_bias"]["source"], "none");
  EXPECT_EQ(line(json::parse(b.out))["properties"]["calibration"]["gyro_bias"]["source"],
            "removed by the OS");
  session["calibration"]["gyro_bias_removed"] = "yes";
  std::ofstream(removed) << session.dump();
  const Outcome bad = run("reconstruct " + removed.string() + " -q");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("calibration.gyro_bias_removed: expected true or false, found a string "
                         "\"yes\""),
            std::string::npos)
      << bad.err;
}

TEST(Cli, AltitudeFollowsTheGroundOfAHillyWalk) {
  // The city walk climbs 8 m and comes down again (a sin² profile, under 2 % steep: "level"
  // for the vertical mode, whose slopes start at 2.5 %): the barometric altitude follows it.
  const Walk w = simulate_and_reconstruct("intermittent-gnss");
  const auto& path = w.truth["path"];
  std::vector<double> errs;
  double top = -1e9;
  std::size_t j = 0;
  for (const json* f : points(w.geojson)) {
    const double t = (*f)["properties"]["t"];
    while (j + 1 < path["t"].size() && path["t"][j + 1].get<double>() <= t) ++j;
    const double z = (*f)["geometry"]["coordinates"][2];
    EXPECT_NEAR(z, (*f)["properties"]["altitude_m"].get<double>(), 6e-4);
    errs.push_back(std::abs(z - path["u_m"][j].get<double>()));
    top = std::max(top, z);
  }
  EXPECT_LT(percentile(errs, 95), 1.0);
  EXPECT_NEAR(top, 8.0, 1.0);
  EXPECT_TRUE(line(w.geojson)["properties"]["calibration"]["altitude"]["barometer"].get<bool>());
}
