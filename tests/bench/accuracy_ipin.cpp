// IPIN 2023 Track 3 training logs, scored as in ../shared/data/README.md: the engine knows the
// first landmark (time and position) only; at every other landmark's time its position is
// compared with the landmark's, and 15 m are added where the estimated floor is wrong.
#include "tests/bench/accuracy_ipin.hpp"
#include "tests/bench/accuracy_position.hpp"

#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/bench/accuracy_split.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "api/getsensordata.hpp"
#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "geo/local_tangent_plane.hpp"

namespace {

// The floor of the last step at or before t (the start's before the first step).
std::optional<int> floor_at(const std::vector<traverse::engine::Step>& steps, double t,
                            std::optional<int> start) {
  std::optional<int> f = start;
  for (const auto& s : steps) {
    if (s.t > t) break;
    f = s.floor;
  }
  return f;
}

}  // namespace

namespace {

// Parsed once a run (a third of the section's time): both modes and the walls of --learn-grid
// read the same files; callers copy the session they change.
const traverse::engine::Session& load(const std::filesystem::path& path) {
  static std::map<std::filesystem::path, traverse::engine::Session> parsed;
  auto it = parsed.find(path);
  if (it == parsed.end())
    it = parsed.emplace(path, traverse::api::parse_getsensordata(read_bytes(path)).session).first;
  return it->second;
}

// Each file's walls as the server would have stored them: post-processed, first landmark only.
std::vector<traverse::engine::WallEvidence> walls_of(
    const std::vector<std::filesystem::path>& files) {
  std::vector<traverse::engine::WallEvidence> out;
  for (const auto& path : files) {
    traverse::engine::Session s = load(path);
    s.control_points.resize(1);
    traverse::engine::EngineConfig config = traverse::engine::config_for(s);
    traverse::geo::resolve_earth_field(s, config);
    const auto r = traverse::engine::reconstruct(s, config, traverse::engine::Mode::post);
    out.push_back(r.summary.walls.value_or(traverse::engine::WallEvidence{}));
  }
  return out;
}

}  // namespace

int run_ipin_bench(const std::string& data_dir, const std::string& only, bool realtime,
                   std::optional<double> grid_azimuth_deg, bool last_known,
                   GridLearning learn_grid) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(data_dir) / "ipin2023-t3";
  if (!fs::is_directory(dir)) {
    std::printf("\nipin2023-t3: %s not found, skipped\n", dir.c_str());
    return 0;
  }
  // Every file of the folder gives its walls (--learn-grid), whatever --only keeps.
  std::vector<fs::path> all_files, files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".txt" && e.path().filename().string().rfind("IPIN", 0) == 0)
      all_files.push_back(e.path());
  std::sort(all_files.begin(), all_files.end());
  for (const auto& f : all_files)
    if (only.empty() || f.filename().string().find(only) != std::string::npos) files.push_back(f);

  char grid_buf[96] = "";
  if (grid_azimuth_deg)
    std::snprintf(grid_buf, sizeof grid_buf, ", wall azimuth %.1f deg given", *grid_azimuth_deg);
  else if (learn_grid != GridLearning::none)
    std::snprintf(grid_buf, sizeof grid_buf, ", walls learnt from the %s files",
                  learn_grid == GridLearning::others ? "other" : "earlier");
  const auto walls = learn_grid == GridLearning::none
                         ? std::vector<traverse::engine::WallEvidence>{}
                         : walls_of(all_files);
  std::printf(
      "\nIPIN 2023 Track 3, %s known, mode %s%s (horizontal error at the landmarks, +15 m where "
      "the floor is wrong)\n",
      last_known ? "first and last landmarks" : "first landmark", realtime ? "realtime" : "post",
      grid_buf);
  std::printf("%-44s %4s %6s %7s %7s %7s %7s %6s %6s\n", "file", "n", "steps", "p50 m", "p75 m",
              "max m", "dist m", "floor!", "grid");
  std::vector<double> pooled, half_a, half_b;
  std::vector<double> file_p75;
  int all_floors_wrong = 0;
  for (const auto& path : files) {
    traverse::engine::Session s = load(path);
    const auto landmarks = s.control_points;
    // The protocol: the first landmark only; the post-processing variant adds the last one.
    s.control_points = {landmarks.front()};
    if (last_known) s.control_points.push_back(landmarks.back());
    traverse::engine::EngineConfig config = traverse::engine::config_for(s);
    traverse::geo::resolve_earth_field(s, config);
    config.grid_azimuth_deg = grid_azimuth_deg;
    if (learn_grid != GridLearning::none) {
      traverse::engine::WallEvidence others;
      for (std::size_t j = 0; j < all_files.size(); ++j) {
        if (all_files[j] == path) {
          if (learn_grid == GridLearning::earlier) break;
          continue;
        }
        others.merge(walls[j]);
      }
      config.grid_azimuth_deg = traverse::engine::learnt_grid_azimuth_deg(others);
      if (config.grid_azimuth_deg) config.grid_learnt_sessions = others.sessions;
    }
    const auto r = traverse::engine::reconstruct(
        s, config, realtime ? traverse::engine::Mode::realtime : traverse::engine::Mode::post);
    const auto& a = r.summary.anchor;
    traverse::geo::LocalTangentPlane ltp(a.lat, a.lon, 0);
    std::vector<double> errors;
    int floors_wrong = 0;
    const std::size_t scored_end = last_known ? landmarks.size() - 1 : landmarks.size();
    for (std::size_t k = 1; k < scored_end; ++k) {
      const auto [e, n] = position_at(r.steps, landmarks[k].t);
      const auto truth = ltp.to_local(landmarks[k].lat, landmarks[k].lon, 0);
      // The IPIN metric adds 15 m for a wrong floor.
      const auto floor = floor_at(r.steps, landmarks[k].t, landmarks.front().floor);
      const bool floor_wrong = landmarks[k].floor && floor != landmarks[k].floor;
      floors_wrong += floor_wrong;
      errors.push_back(std::hypot(e - a.e_m - truth.e_m, n - a.n_m - truth.n_m) +
                       (floor_wrong ? 15.0 : 0.0));
    }
    std::vector<EastNorth> at;
    for (const auto& st : r.steps) at.push_back({st.e_m - a.e_m, st.n_m - a.n_m});
    std::vector<ReferencePoint> refs;
    for (const auto& l : landmarks) {
      const auto tl = ltp.to_local(l.lat, l.lon, 0);
      refs.push_back({l.t, tl.e_m, tl.n_m});
    }
    dump_walk(path.stem().string(), r.steps, at, refs);
    pooled.insert(pooled.end(), errors.begin(), errors.end());
    const Half half = half_of(path.filename().string(), kIpinSplit);
    if (half != Half::none) {
      auto& into = half == Half::a ? half_a : half_b;
      into.insert(into.end(), errors.begin(), errors.end());
    }
    file_p75.push_back(percentile(errors, 75));
    all_floors_wrong += floors_wrong;
    std::printf("%-44s %4zu %6d %7.2f %7.2f %7.2f %7.1f %6d %6.1f\n", path.filename().c_str(),
                errors.size(), r.summary.steps, percentile(errors, 50), percentile(errors, 75),
                *std::max_element(errors.begin(), errors.end()), r.summary.distance_m, floors_wrong,
                r.summary.grid_azimuth_deg);
  }
  std::printf("%-44s %4zu %6s %7.2f %7.2f %7.2f %7s %6d\n", "POOLED", pooled.size(), "",
              percentile(pooled, 50), percentile(pooled, 75),
              pooled.empty() ? NAN : *std::max_element(pooled.begin(), pooled.end()), "",
              all_floors_wrong);
  auto print_half = [](const char* half, const char* label, const std::vector<double>& e) {
    std::printf("  half %s: %-34s %4zu %6s %7.2f %7.2f\n", half, label, e.size(), "",
                percentile(e, 50), percentile(e, 75));
  };
  print_half("A", kIpinSplit.a_label, half_a);
  print_half("B", kIpinSplit.b_label, half_b);
  // The protocol's figures only: a variant knowing more (a grid, the last landmark) or scoring
  // fewer files is not the figure the targets are about.
  if (only.empty() && !grid_azimuth_deg && !last_known && learn_grid == GridLearning::none) {
    // Issue 27's targets: real time on each half (its settings must carry over from one half to
    // the other), post pooled; the others for reference.
    const std::string name = std::string("ipin2023-t3 ") + (realtime ? "realtime" : "post");
    const double half_target = realtime ? 3.3 : NAN;
    record_figure({name + " pooled", "P75, floors scored", percentile(pooled, 75),
                   realtime ? NAN : 3.0, "m"});
    record_figure(
        {name + " half A", "P75, floors scored", percentile(half_a, 75), half_target, "m"});
    record_figure(
        {name + " half B", "P75, floors scored", percentile(half_b, 75), half_target, "m"});
  }
  std::printf(
      "targets (issue 27): first landmark only, floors scored, post <= 3.0 m pooled, realtime "
      "<= 3.3 m on each half; first and last known <= 1.5 m (file p75 max here: %.2f m)\n",
      file_p75.empty() ? NAN : *std::max_element(file_p75.begin(), file_p75.end()));
  return 0;
}
