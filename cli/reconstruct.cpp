// traverse reconstruct: a recorded session in, its walk as GeoJSON out.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "api/geojson.hpp"
#include "api/parse_error.hpp"
#include "api/sensorlogger.hpp"
#include "api/session_format.hpp"
#include "api/walls_json.hpp"
#include "base/ascii.hpp"
#include "cli/cli.hpp"
#include "engine/engine.hpp"
#include "engine/step_length.hpp"
#include "engine/validation.hpp"
#include "geo/reconstruct_walk.hpp"

namespace traverse::cli {

namespace {

constexpr const char* kHelp = R"(usage: traverse reconstruct FILE|FOLDER [options]

FILE is a traverse-session/1 JSON, an IPIN GetSensorData log, or a Sensor Logger export (its
zip, or its JSON); FOLDER is an unzipped Sensor Logger export (the folder of its CSVs).

Reconstructs the walk recorded in FILE step by step (step detection, step length from the
step frequency, compass azimuth with tilt compensation and calibration, gyroscope bridging of
magnetic disturbances, barometric altitude with stairs, slopes and elevator rides) and writes
a GeoJSON FeatureCollection: one Point per step (with the altitude as Z) with its time,
length, frequency, azimuth, azimuth source, disturbance flag, error ellipse (sigma_e_m,
sigma_n_m, rho_en), altitude_m, altitude_datum (start: relative to the start; ellipsoid:
above the WGS84 ellipsoid, once a control point's height is known; in post mode a walk with
one is in ellipsoid throughout), vertical_mode (level, slope, stairs, elevator) and floor, and
one LineString of the whole walk whose properties summarise the session and the calibration
found.

The walk starts at the session's first control point, else at its first trustworthy GNSS fix,
else at a local origin (then coordinates are metres east/north of the start). In post mode
the walk is adjusted by least squares between all its control points; in real time each
control point corrects the position when the walk passes it. The altitude is relative to the
start unless the first control point has one.

options:
  --format F        input format: auto (default, from the content), native
                    (traverse-session/1 JSON), getsensordata (IPIN GetSensorData log),
                    sensorlogger-zip or sensorlogger-json (Sensor Logger exports)
  --crs CRS         output CRS: EPSG:4326 (default, lon/lat), any CRS PROJ knows
                    (EPSG:2056, EPSG:32632, a PROJ string, WKT, the CRS's exact name) or UTM
                    (the start's UTM zone); azimuths are then grid azimuths (meridian
                    convergence applied)
  -o, --output OUT  write to OUT (default: standard output)
  --declination DEG magnetic declination to use instead of the World Magnetic Model's
  --grid-azimuth DEG the azimuth of the building's walls (true, degrees, any of the four):
                    straight stretches walked along them hold the heading where the compass
                    is disturbed (read it off a floor plan; not learnt from the walk)
  --walls-from FILE the building's walls learnt from earlier walks in it: FILE is a GeoJSON
                    this command wrote (or the server's /trajectory), repeat the option for
                    each; their calibration.walls are pooled and used as the grid when three
                    walks or more give 150 m of straight walking that agrees (one walk's walls
                    carry its compass's error, many walks' much less); a note says when not
  --storey-height M the building's storey height for floor indices (default 3 m); floors
                    are counted from the first control point's floor
  --mode M          post (default): the headings are smoothed with the whole walk after the
                    real-time pass; realtime: every step exactly as it was decided live
  --height M        the walker's height, seeds the step-length model
  --leg-length M    the walker's leg length (preferred to the height when both are given)
  --step-model A,B  the walker's own step model, length = A + B * frequency (metres, Hz),
                    e.g. learnt from an earlier session with GNSS (overrides height/leg)
  -q, --quiet       no summary line on standard error
  -h, --help        this text

exit status: 0 written; 2 bad input or usage (one line on standard error says what and
where); 1 any other failure.
)";

// The files of an unzipped Sensor Logger export, named as inside its zip. Only the CSVs are read
// (the parser lists the others as not used, as it does for a zip's).
std::vector<api::SensorLoggerFile> export_files_in(const std::string& folder) {
  std::vector<api::SensorLoggerFile> files;
  bool any_csv = false;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const bool csv = base::iequals(entry.path().extension().string(), ".csv");
    any_csv = any_csv || csv;
    files.push_back(
        {entry.path().filename().string(), csv ? read_file(entry.path().string()) : ""});
  }
  if (!any_csv)
    throw std::runtime_error(folder +
                             ": a folder without CSV files (expected an unzipped Sensor Logger "
                             "export: Accelerometer.csv, Gyroscope.csv, …)");
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  return files;
}

std::invalid_argument out_of_range(const char* option, double lo, double hi,
                                   const std::string& found) {
  char expected[96];
  std::snprintf(expected, sizeof expected, "%s: expected metres between %g and %g, found ", option,
                lo, hi);
  return std::invalid_argument(expected + found);
}

}  // namespace

int reconstruct_main(const Args& args) {
  std::string file, format = "auto", output = "-", value;
  geo::WalkOptions options;  // what the walk is reconstructed with
  std::vector<std::string> walls_from;
  bool quiet = false;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (asks_for_help(a)) return print_help(kHelp);
      if (a == "-q" || a == "--quiet") {
        quiet = true;
      } else if (take_option(args, i, "--format", value)) {
        if (value != "auto" && value != "native" && value != "getsensordata" &&
            value != api::kSensorLoggerZipFormat && value != api::kSensorLoggerJsonFormat)
          throw std::invalid_argument(
              "--format: expected auto, native, getsensordata, sensorlogger-zip or "
              "sensorlogger-json, found '" +
              value + "'");
        format = value;
      } else if (take_option(args, i, "--mode", value)) {
        const auto m = engine::mode_from_string(value);
        if (!m)
          throw std::invalid_argument("--mode: expected post or realtime, found '" + value + "'");
        options.mode = *m;
      } else if (take_option(args, i, "--step-model", value)) {
        const auto comma = value.find(',');
        if (comma == std::string::npos)
          throw std::invalid_argument(
              "--step-model: expected A,B (metres, metres per Hz), found '" + value + "'");
        const double a_m = parse_number("--step-model A", value.substr(0, comma));
        const double b_m_per_hz = parse_number("--step-model B", value.substr(comma + 1));
        if (!(a_m + 1.8 * b_m_per_hz > 0.2 && a_m + 1.8 * b_m_per_hz < 1.5))
          throw std::invalid_argument(
              "--step-model: A + 1.8 B (the step at 1.8 Hz) must be between "
              "0.2 and 1.5 m, found " +
              value);
        options.step_model = geo::walker_step_model(a_m, b_m_per_hz);
      } else if (take_option(args, i, "--crs", value)) {
        options.crs = value;
      } else if (take_option(args, i, "-o", value) || take_option(args, i, "--output", value)) {
        output = value;
      } else if (take_option(args, i, "--declination", value)) {
        const double deg = parse_number("--declination", value);
        if (!(deg >= -180 && deg <= 180))
          throw std::invalid_argument(
              "--declination: expected degrees between -180 and 180 (east positive), found " +
              value);
        options.declination_deg = deg;
      } else if (take_option(args, i, "--grid-azimuth", value)) {
        const double deg = parse_number("--grid-azimuth", value);
        if (!(deg >= -360 && deg <= 360))
          throw std::invalid_argument(
              "--grid-azimuth: expected degrees between -360 and 360, found " + value);
        options.grid_azimuth_deg = deg;
      } else if (take_option(args, i, "--walls-from", value)) {
        walls_from.push_back(value);
      } else if (take_option(args, i, "--storey-height", value)) {
        options.storey_height_m = parse_number("--storey-height", value);
        if (!(*options.storey_height_m >= 1.5 && *options.storey_height_m <= 10))
          throw out_of_range("--storey-height", 1.5, 10, value);
      } else if (take_option(args, i, "--height", value)) {
        options.height_m = parse_number("--height", value);
        if (!(*options.height_m >= engine::kMinHeightM && *options.height_m <= engine::kMaxHeightM))
          throw out_of_range("--height", engine::kMinHeightM, engine::kMaxHeightM, value);
      } else if (take_option(args, i, "--leg-length", value)) {
        options.leg_length_m = parse_number("--leg-length", value);
        if (!(*options.leg_length_m >= engine::kMinLegLengthM &&
              *options.leg_length_m <= engine::kMaxLegLengthM))
          throw out_of_range("--leg-length", engine::kMinLegLengthM, engine::kMaxLegLengthM, value);
      } else if (!a.empty() && a[0] == '-' && a != "-") {
        throw std::invalid_argument("unknown option " + a + " (see traverse reconstruct --help)");
      } else if (file.empty()) {
        file = a;
      } else {
        throw std::invalid_argument("one input file expected, found a second: " + a);
      }
    }
    if (file.empty()) throw std::invalid_argument("missing FILE (see traverse reconstruct --help)");
    if (options.grid_azimuth_deg && !walls_from.empty())
      throw std::invalid_argument("--grid-azimuth and --walls-from: give one or the other");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "traverse reconstruct: %s\n", e.what());
    return kExitBadInput;
  }

  engine::WallEvidence walls;
  for (const auto& f : walls_from) {
    try {
      walls.merge(api::walls_from_json(read_file(f)));
    } catch (const api::ParseError& e) {
      std::fprintf(stderr, "traverse reconstruct: --walls-from %s: %s\n", f.c_str(), e.what());
      return kExitBadInput;
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "traverse reconstruct: --walls-from: %s\n", e.what());
      return kExitBadInput;
    }
  }

  std::string bytes;
  api::ParsedSession parsed;
  try {
    if (std::filesystem::is_directory(file)) {
      if (format != "auto" && format != api::kSensorLoggerZipFormat)
        throw std::runtime_error("--format " + format + ": " + file +
                                 " is a folder, read as an unzipped Sensor Logger export");
      parsed = api::parse_sensorlogger_files(export_files_in(file));
    } else {
      bytes = read_file(file);
      parsed = api::parse_session(bytes, format);
    }
  } catch (const api::ParseError& e) {
    std::fprintf(stderr, "traverse reconstruct: %s: %s\n", file.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "traverse reconstruct: %s\n", e.what());
    return kExitBadInput;
  }
  bytes.clear();
  bytes.shrink_to_fit();
  engine::Session& session = parsed.session;

  const engine::ValidationReport report = validate(session);
  if (!report.usable()) {
    std::fprintf(stderr, "traverse reconstruct: %s: %s\n", file.c_str(),
                 report.first_error().c_str());
    return kExitBadInput;
  }

  if (!walls_from.empty() && !learnt_grid_azimuth_deg(walls) && !quiet) {
    const engine::WallEvidenceSettings need;
    std::fprintf(stderr,
                 "note: --walls-from: %d walks, %.0f m straight, concentration %.2f: too weak "
                 "for a grid (%d walks, %.0f m, %.2f needed); none used\n",
                 walls.sessions, walls.straight_m, walls.concentration(), need.min_sessions,
                 need.min_straight_m, need.min_concentration);
  }
  if (!walls_from.empty()) options.walls = &walls;
  geo::PlacedWalk walk;
  try {
    walk = geo::reconstruct_walk(session, options);
  } catch (const geo::UnknownCrs& e) {
    std::fprintf(stderr, "traverse reconstruct: --crs: %s\n", e.what());
    return kExitBadInput;
  }
  const engine::Reconstruction& r = walk.reconstruction;
  const std::string& field_note = walk.field_note;
  api::TrajectoryInfo info{&session, &r.summary, &r.steps, &walk.placement, options.mode, &r.fixes};
  write_file(output, api::write_trajectory_geojson(info));

  if (!quiet) {
    for (const auto& n : parsed.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
    if (!field_note.empty()) std::fprintf(stderr, "note: %s\n", field_note.c_str());
    for (const auto& i : r.summary.issues)
      std::fprintf(stderr, "%s: %s\n", i.severity == engine::Severity::error ? "error" : "warning",
                   describe(i).c_str());
    if (r.summary.grid_learnt_sessions > 0)
      std::fprintf(stderr, "note: the building's walls learnt from %d walks: %.1f deg\n",
                   r.summary.grid_learnt_sessions, r.summary.grid_azimuth_deg);
    std::fprintf(stderr,
                 "%s: %d steps, %.1f m in %.0f s; start: %s; compass calibration: %s; "
                 "gyro bias: %s; %d disturbed steps%s%s\n",
                 file.c_str(), r.summary.steps, r.summary.distance_m, r.summary.duration_s,
                 std::string(to_string(r.summary.anchor.kind)).c_str(),
                 r.summary.mag_calibration.c_str(), r.summary.gyro_bias_source.c_str(),
                 r.summary.disturbed_steps, output == "-" ? "" : " -> ",
                 output == "-" ? "" : output.c_str());
  }
  return kExitOk;
}

}  // namespace traverse::cli
