// The IPIN 2021 HafenCity University figure-eight (Samsung S10 in the hand, 100 Hz grid, two
// laps of a figure eight with waypoints surveyed in ETRS89 / UTM 32N): the first waypoint is
// given as the known start, the position is estimated at every other waypoint's time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "geo/crs.hpp"
#include "geo/georeference.hpp"
#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"

namespace {

namespace fs = std::filesystem;

// Whitespace-separated rows of numbers; the first column is Unix time in milliseconds.
std::vector<std::vector<double>> read_rows(const fs::path& p) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<double> r;
    double v;
    while (ss >> v) r.push_back(v);
    if (!r.empty()) rows.push_back(std::move(r));
  }
  return rows;
}

// ETRS89 / UTM 32N to latitude/longitude, by Newton's method on PROJ's forward transform
// (the benchmark needs the inverse for a handful of points only).
std::pair<double, double> from_utm(const traverse::geo::CrsTransform& utm, double x, double y) {
  double lat = 53.54, lon = 9.99;  // HafenCity
  for (int i = 0; i < 20; ++i) {
    const auto p = utm.forward(lat, lon);
    const double h = 1e-6;
    const auto pl = utm.forward(lat + h, lon), po = utm.forward(lat, lon + h);
    const double a = (pl.x - p.x) / h, b = (po.x - p.x) / h, c = (pl.y - p.y) / h,
                 d = (po.y - p.y) / h;
    const double ex = x - p.x, ey = y - p.y, det = a * d - b * c;
    lat += (d * ex - b * ey) / det;
    lon += (-c * ex + a * ey) / det;
    if (std::hypot(ex, ey) < 1e-4) break;
  }
  return {lat, lon};
}

}  // namespace

int run_hcu_bench(const std::string& data_dir, bool realtime) {
  const fs::path dir = fs::path(data_dir) / "ipin21-hcu" / "EightExperiment";
  if (!fs::is_directory(dir)) {
    std::printf("\nipin21-hcu: %s not found, skipped\n", dir.c_str());
    return 0;
  }
  const auto acc = read_rows(dir / "acc.csv"), gyr = read_rows(dir / "gyr.csv"),
             mag = read_rows(dir / "mag.csv"), bar = read_rows(dir / "bar.csv"),
             ref = read_rows(dir / "ref.csv");
  if (acc.empty() || ref.size() < 2) {
    std::printf("ipin21-hcu: no samples or waypoints in %s\n", dir.c_str());
    return 1;
  }
  const double t0_ms = acc.front()[0];
  traverse::engine::Session s;
  s.format = "ipin21-hcu";
  s.t0_unix = t0_ms / 1000.0;
  s.device.placement = traverse::engine::DevicePlacement::hand;
  s.device.forward_axis = "+y";
  // The rates are Android's drift-compensated gyroscope: integrated alone over the 130 s walk,
  // the azimuth stays within 8° of one offset from the true path's (a bias under 0.06°/s).
  // Without saying so, the heading filter sets out with no bias known (1.5°/s) and fits one to
  // the building's bent compass: p75 post 11.7 m, real time 24.9 m.
  s.gyroscope_bias_removed = true;
  auto fill = [&](const std::vector<std::vector<double>>& rows, traverse::engine::Vec3Series& out) {
    for (const auto& r : rows) {
      if (r.size() < 4) continue;
      out.t.push_back((r[0] - t0_ms) / 1000.0);
      out.x.push_back(r[1]);
      out.y.push_back(r[2]);
      out.z.push_back(r[3]);
    }
  };
  fill(acc, s.accelerometer);
  fill(gyr, s.gyroscope);
  fill(mag, s.magnetometer);
  for (const auto& r : bar)
    if (r.size() >= 2) {
      s.barometer.t.push_back((r[0] - t0_ms) / 1000.0);
      s.barometer.pressure_hpa.push_back(r[1]);
    }
  const traverse::geo::CrsTransform utm("EPSG:25832");
  const auto [lat0, lon0] = from_utm(utm, ref.front()[1], ref.front()[2]);
  traverse::engine::ControlPoint start;
  start.t = (ref.front()[0] - t0_ms) / 1000.0;
  start.lat = lat0;
  start.lon = lon0;
  start.alt = ref.front()[3];
  start.sigma_m = 0.1;
  start.name = "waypoint 1";
  s.control_points = {start};

  traverse::engine::EngineConfig config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(
      s, config, realtime ? traverse::engine::Mode::realtime : traverse::engine::Mode::post);
  const auto placed = traverse::geo::place(r.steps, r.summary.anchor, "EPSG:25832");
  std::vector<double> errors;
  for (std::size_t k = 1; k < ref.size(); ++k) {
    const double t = (ref[k][0] - t0_ms) / 1000.0;
    double x = placed.start.x, y = placed.start.y;  // the summit at or before t
    for (std::size_t i = 0; i < r.steps.size() && r.steps[i].t <= t; ++i) {
      x = placed.steps[i].x;
      y = placed.steps[i].y;
    }
    errors.push_back(std::hypot(x - ref[k][1], y - ref[k][2]));
  }
  std::vector<EastNorth> at;
  for (const auto& p : placed.steps) at.push_back({p.x - placed.start.x, p.y - placed.start.y});
  std::vector<ReferencePoint> refs;
  for (const auto& w : ref)
    refs.push_back({(w[0] - t0_ms) / 1000.0, w[1] - placed.start.x, w[2] - placed.start.y});
  dump_walk("hcu", r.steps, at, refs);
  double path = 0;
  for (std::size_t k = 1; k < ref.size(); ++k)
    path += std::hypot(ref[k][1] - ref[k - 1][1], ref[k][2] - ref[k - 1][2]);
  std::printf(
      "\nIPIN 2021 HCU figure eight, first waypoint known, mode %s: %zu waypoints, %d steps, "
      "%.1f m walked (waypoint polyline %.1f m)\n",
      realtime ? "realtime" : "post", errors.size(), r.summary.steps, r.summary.distance_m, path);
  std::printf("error at the waypoints: p50 %.2f m, p75 %.2f m, max %.2f m, at the end %.2f m\n",
              percentile(errors, 50), percentile(errors, 75),
              *std::max_element(errors.begin(), errors.end()), errors.back());
  // A reference beside the targets: one walk, not a figure to tune on.
  record_figure({std::string("ipin21-hcu figure eight, ") + (realtime ? "realtime" : "post"),
                 "P75 at the waypoints", percentile(errors, 75), NAN, "m"});
  const auto& sm = r.summary;
  std::printf(
      "compass: calibration %s (coverage %.2f), %d of %d steps disturbed, gyroscope bias %s, "
      "heading bias residual %.2f deg/s\n",
      sm.mag_calibration.c_str(), sm.mag_coverage, sm.disturbed_steps, sm.steps,
      sm.gyro_bias_source.c_str(), sm.heading_bias_residual_deg_s);
  return 0;
}
