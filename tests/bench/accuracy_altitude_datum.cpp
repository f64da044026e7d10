#include "tests/bench/accuracy_altitude_datum.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/engine.hpp"
#include "geo/georeference.hpp"
#include "sim/simulator.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/sim_altitude.hpp"

int run_altitude_datum_bench() {
  using traverse::testing::max_false_altitude_step;
  using traverse::testing::true_ellipsoidal_height;
  const auto sim = traverse::sim::simulate("late-control-point");
  traverse::engine::Session s = sim.session;
  auto config = traverse::engine::config_for(s);
  traverse::geo::resolve_earth_field(s, config);
  std::printf(
      "\naltitude datum, simulated late-control-point walk (the mark's height known %.0f s "
      "after the first step)\n",
      s.control_points.front().t - sim.truth.steps.front().t);
  double post_false = NAN;
  for (const auto mode : {traverse::engine::Mode::post, traverse::engine::Mode::realtime}) {
    const auto r = traverse::engine::reconstruct(s, config, mode);
    const bool post = mode == traverse::engine::Mode::post;
    double worst = 0;
    int start = 0;
    for (const auto& st : r.steps) {
      start += st.altitude_datum == traverse::engine::AltitudeDatum::start;
      if (st.altitude_datum == traverse::engine::AltitudeDatum::ellipsoid)
        worst = std::max(worst, std::abs(st.altitude_m - true_ellipsoidal_height(sim.truth, st.t)));
    }
    // Real time, the change of datum is not a height change (the profile is broken there).
    const double false_step = max_false_altitude_step(r.steps, sim.truth, !post);
    if (post) post_false = false_step;
    std::printf(
        "%-8s largest false altitude step %.3f m%s (target <= 1 m); %d of %zu steps "
        "relative to the start; worst |error| above the ellipsoid %.2f m\n",
        post ? "post" : "realtime", false_step, post ? "" : " within a datum", start,
        r.steps.size(), worst);
  }
  record_figure({"sim late control point", "max false altitude step", post_false, 1.0, "m"});
  return 0;
}
