// The engine on simulated walks with known truth: the motion-type confusion on the simulator's
// `motion-patterns` walk (seeds the dictionary was not learnt from), and the altitude error on
// stairs, an elevator ride and a slope.
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/sim_truth.hpp"

namespace {

using traverse::testing::nearest_truth_step;
using traverse::testing::true_height;

traverse::engine::Reconstruction run(const traverse::sim::Simulation& sim,
                                     std::optional<double> storey = {}) {
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  config.storey_height_m = storey;
  return traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
}

void motion_confusion() {
  using traverse::engine::kMotionTypes;
  for (const char* placement : {"belt", "hand"}) {
    std::array<std::array<int, kMotionTypes>, kMotionTypes> m{};
    int right = 0, all = 0;
    for (std::uint64_t seed : {21u, 22u, 23u}) {
      traverse::sim::ScenarioOptions o;
      o.seed = seed;
      o.placement = placement;
      o.store_calibration = true;
      const auto sim = traverse::sim::simulate("motion-patterns", o);
      for (const auto& st : run(sim).steps) {
        const traverse::sim::TruthStep* best = nearest_truth_step(sim.truth, st.t);
        if (!best || std::abs(best->t - st.t) > 0.3) continue;
        ++m[traverse::engine::index_of(best->motion)][traverse::engine::index_of(st.motion)];
        right += best->motion == st.motion;
        ++all;
      }
    }
    // The target (>= 95 % right) as the upper bound the scoreboard compares with.
    record_figure({std::string("sim motion-patterns, ") + placement, "motion type wrong",
                   100.0 - 100.0 * right / all, 5.0, "%"});
    std::printf(
        "\nmotion types, simulated motion-patterns walk, %s, seeds 21-23: %d of %d right "
        "(%.1f %%; target >= 95 %%)\n%-12s",
        placement, right, all, 100.0 * right / all, "truth \\ got");
    for (const auto t : traverse::engine::kAllMotionTypes)
      std::printf(" %11s", std::string(traverse::engine::to_string(t)).c_str());
    std::printf("\n");
    for (const auto t : traverse::engine::kAllMotionTypes) {
      std::printf("%-12s", std::string(traverse::engine::to_string(t)).c_str());
      for (const int n : m[traverse::engine::index_of(t)]) std::printf(" %11d", n);
      std::printf("\n");
    }
  }
}

void altitude() {
  std::printf("\naltitude on simulated walks (real time; target: final error <= 0.3 m)\n");
  struct Case {
    const char* scenario;
    std::optional<double> storey;
  };
  for (const Case c : {Case{"floors", 3.06}, Case{"stairs-down", 3.91}, Case{"slope", {}}}) {
    const auto sim = traverse::sim::simulate(c.scenario);
    const auto r = run(sim, c.storey);
    const std::string figure = std::string("sim altitude, ") + c.scenario;
    if (r.steps.empty()) {  // no figure would read as a pass on the scoreboard
      record_figure({figure, "|end error|", NAN, 0.3, "m"});
      continue;
    }
    const double h0 = r.steps.front().altitude_m - true_height(sim.truth, r.steps.front().t);
    double worst = 0;
    for (const auto& st : r.steps)
      worst = std::max(worst, std::abs(st.altitude_m - h0 - true_height(sim.truth, st.t)));
    const auto& last = r.steps.back();
    const double end_error = last.altitude_m - h0 - true_height(sim.truth, last.t);
    record_figure({figure, "|end error|", std::abs(end_error), 0.3, "m"});
    std::printf("%-12s end error %+.2f m, worst %.2f m, end floor %s, %zu elevator ride(s)",
                c.scenario, end_error, worst,
                last.floor ? std::to_string(*last.floor).c_str() : "-",
                r.summary.elevator_rides.size());
    for (const auto& ride : r.summary.elevator_rides) std::printf(" (%+.2f m)", ride.height_m);
    std::printf("\n");
  }
}

}  // namespace

int run_sim_bench() {
  motion_confusion();
  altitude();
  return 0;
}
