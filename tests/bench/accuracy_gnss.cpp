// GNSS fusion on simulated walks with known truth: the trajectory must be no worse than the
// fixes where the fixes are good (issue 27: post-processed, RMS at the fixes' times ≤ 0.7 × the
// fixes' own RMS, on every walk with GNSS).
#include "tests/bench/accuracy_gnss.hpp"

#include <cstdio>
#include <string>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/sim_truth.hpp"

int run_gnss_sim_bench() {
  std::printf(
      "\nGNSS on simulated walks: RMS horizontal error at the fixes' times (target: trajectory "
      "<= 0.7 x fixes, post)\n%-20s %6s %9s %10s %7s %10s %7s %9s\n",
      "scenario", "fixes", "RMS fix", "post traj", "ratio", "live traj", "ratio", "innov.rej");
  for (const std::string& name : traverse::sim::scenario_names()) {
    const auto sim = traverse::sim::simulate(name);
    if (sim.session.gnss.t.empty()) continue;
    traverse::engine::Session s = sim.session;
    auto config = traverse::engine::config_for(s);
    traverse::geo::resolve_earth_field(s, config);
    const auto post = traverse::engine::reconstruct(s, config, traverse::engine::Mode::post);
    const auto live = traverse::engine::reconstruct(s, config, traverse::engine::Mode::realtime);
    const auto p = traverse::testing::compare_at_fixes(post, sim);
    const auto l = traverse::testing::compare_at_fixes(live, sim);
    if (p.fixes == 0) continue;  // no fix while walking (standing, indoors)
    int innovation = 0;
    for (const auto& f : live.fixes) innovation += f.reason == "innovation";
    std::printf("%-20s %6d %7.2f m %8.2f m %7.2f %8.2f m %7.2f %9d\n", name.c_str(), p.fixes,
                p.rms_fixes_m, p.rms_trajectory_m, p.ratio(), l.rms_trajectory_m, l.ratio(),
                innovation);
    record_figure({"sim gnss " + name, "RMS traj / RMS fixes (post)", p.ratio(), 0.7, "ratio"});
    record_figure({"sim gnss " + name, "RMS traj / RMS fixes (realtime)", l.ratio(), NAN, "ratio"});
  }
  return 0;
}
