// Microsoft Indoor Location 2020, site 1 (a shopping mall, floors F1 and F2, phones held flat by
// many surveyors): the first waypoint known, the error at every other waypoint's time, the 75th
// percentile pooled over the walks (../shared/data/README.md). The floors are the two halves:
// a figure that differs much between them fits one building's corridors, not walking.
//
// Beside the error it prints what explains it: the ratio of walked to surveyed distance between
// consecutive waypoints (the step-length scale) and the heading error of each leg (its median
// signed value is a bias common to the dataset: declination, misalignment, or the floor plan's
// own frame).
//
// What those said in December 2026 (post, pooled 5.67 m):
//  - The heading bias, −3.7° (F1 −2.9°, F2 −4.7°), is the compass's own (median −4.0°) on both
//    floors, over many phones and walkers. The declination applied (−5.7°, World Magnetic Model) is
//    right on the IPIN 2023 museum, whose landmarks are surveyed on WGS84: there the bias is 0.0°
//    (compass −1.3°). So it is the floor plans' frame (placed north-up on WGS84 by the converter),
//    not ours, and it is not corrected here.
//  - Each walk's heading error is mostly one offset (the mall's field near its start), but even
//    with that offset and the walk's distance scale both fitted to the truth (real-time
//    azimuths), the pooled P75 is 4.1 m: what is left varies inside the walk, where no constant
//    reaches.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "api/native_session.hpp"
#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "geo/local_tangent_plane.hpp"
#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_position.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"

namespace {

namespace fs = std::filesystem;

struct Waypoint {
  double t = 0, lat = 0, lon = 0;
};

struct FloorScore {
  std::vector<double> errors, distance_ratios, heading_errors_deg;
  int walks = 0, failed = 0, steps = 0;
};

double wrap_deg(double a) {
  return std::remainder(a, 360.0);
}

// One walk: its waypoints against the reconstruction's positions at their times.
void score_walk(const fs::path& session_path, bool realtime, FloorScore& out) {
  const fs::path truth_path =
      session_path.parent_path() /
      (session_path.filename().string().substr(0, session_path.filename().string().find('.')) +
       ".truth.json");
  const auto truth = nlohmann::json::parse(read_bytes(truth_path));
  std::vector<Waypoint> wp;
  for (const auto& l : truth.at("landmarks"))
    wp.push_back({l.at("t").get<double>(), l.at("lat").get<double>(), l.at("lon").get<double>()});
  if (wp.size() < 2) return;
  traverse::engine::Session s =
      traverse::api::parse_native_session(read_bytes(session_path)).session;
  traverse::engine::EngineConfig config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  const auto r = traverse::engine::reconstruct(
      s, config, realtime ? traverse::engine::Mode::realtime : traverse::engine::Mode::post);
  ++out.walks;
  out.steps += r.summary.steps;
  const auto& a = r.summary.anchor;
  if (!a.resolved && a.kind == traverse::engine::Anchor::Kind::none) {
    ++out.failed;
    return;
  }
  traverse::geo::LocalTangentPlane ltp(wp.front().lat, wp.front().lon, 0);
  std::vector<std::pair<double, double>> est, ref;
  for (const Waypoint& w : wp) {
    const auto [e, n] = position_at(r.steps, w.t);
    est.push_back({e - a.e_m, n - a.n_m});
    const auto tl = ltp.to_local(w.lat, w.lon, 0);
    ref.push_back({tl.e_m, tl.n_m});
  }
  for (std::size_t k = 1; k < wp.size(); ++k)
    out.errors.push_back(std::hypot(est[k].first - ref[k].first, est[k].second - ref[k].second));
  // Legs long enough for a direction (a few steps): scale and heading of each.
  for (std::size_t k = 1; k < wp.size(); ++k) {
    const double de = ref[k].first - ref[k - 1].first, dn = ref[k].second - ref[k - 1].second;
    const double ee = est[k].first - est[k - 1].first, en = est[k].second - est[k - 1].second;
    const double surveyed = std::hypot(de, dn), walked = std::hypot(ee, en);
    if (surveyed < 3.0) continue;
    out.distance_ratios.push_back(walked / surveyed);
    if (walked > 1.0)
      out.heading_errors_deg.push_back(
          wrap_deg((std::atan2(ee, en) - std::atan2(de, dn)) * 180.0 / std::numbers::pi));
  }
}

void print_floor(const char* name, const FloorScore& f) {
  std::vector<double> abs_heading;
  for (double h : f.heading_errors_deg) abs_heading.push_back(std::abs(h));
  std::printf("%-8s %5d %6d %6zu %7.2f %7.2f %7.2f %9.2f %9.1f %9.1f\n", name, f.walks, f.steps,
              f.errors.size(), percentile(f.errors, 50), percentile(f.errors, 75),
              f.errors.empty() ? NAN : *std::max_element(f.errors.begin(), f.errors.end()),
              percentile(f.distance_ratios, 50), percentile(abs_heading, 50),
              percentile(f.heading_errors_deg, 50));
}

}  // namespace

int run_msil_bench(const std::string& data_dir, bool realtime) {
  const fs::path dir = fs::path(data_dir) / "msil2020-site1";
  if (!fs::is_directory(dir)) {
    std::printf("\nmsil2020-site1: %s not found, skipped\n", dir.c_str());
    return 0;
  }
  std::printf(
      "\nMicrosoft Indoor Location 2020, site 1, first waypoint known, mode %s (horizontal error "
      "at the other waypoints; legs of 3 m or more: walked/surveyed distance, heading error)\n",
      realtime ? "realtime" : "post");
  std::printf("%-8s %5s %6s %6s %7s %7s %7s %9s %9s %9s\n", "floor", "walks", "steps", "n", "p50 m",
              "p75 m", "max m", "dist×", "|head|°", "head°");
  FloorScore pooled;
  for (const char* floor : {"F1", "F2"}) {
    std::vector<fs::path> sessions;
    if (fs::is_directory(dir / floor))
      for (const auto& e : fs::directory_iterator(dir / floor))
        if (e.path().string().ends_with(".session.json")) sessions.push_back(e.path());
    std::sort(sessions.begin(), sessions.end());
    FloorScore f;
    for (const auto& p : sessions) {
      try {
        score_walk(p, realtime, f);
      } catch (const std::exception& e) {
        std::printf("%s: %s\n", p.filename().c_str(), e.what());
        ++f.failed;
      }
    }
    print_floor(floor, f);
    if (f.failed) std::printf("  %d walks could not be scored\n", f.failed);
    if (!realtime)
      record_figure({std::string("msil2020-site1 ") + floor, "P75 (post)", percentile(f.errors, 75),
                     3.3, "m"});
    pooled.walks += f.walks;
    pooled.steps += f.steps;
    pooled.failed += f.failed;
    for (std::vector<double> FloorScore::*v :
         {&FloorScore::errors, &FloorScore::distance_ratios, &FloorScore::heading_errors_deg})
      (pooled.*v).insert((pooled.*v).end(), (f.*v).begin(), (f.*v).end());
  }
  print_floor("POOLED", pooled);
  record_figure({"msil2020-site1 pooled", realtime ? "P75 (realtime)" : "P75 (post)",
                 percentile(pooled.errors, 75), realtime ? NAN : 3.0, "m"});
  return 0;
}
