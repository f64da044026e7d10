// accuracy_bench [DATA_DIR] [SECTION] [OPTIONS]: the one accuracy benchmark of issue 27, every
// dataset at once, ending with the scoreboard (each figure beside its target). See --help.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "engine/engine.hpp"
#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_altitude_datum.hpp"
#include "tests/bench/accuracy_gnss.hpp"
#include "tests/bench/accuracy_ipin.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/bench/accuracy_split.hpp"

namespace {

void print_help() {
  std::printf(
      "usage: accuracy_bench [DATA_DIR] [--ipin|--msil|--hcu|--oxford|--sensorlogger|--sim]\n"
      "                      [--post|--realtime] [--only FILE-SUBSTRING] [--last-known]\n"
      "                      [--grid-azimuth DEG | --learn-grid | --learn-grid-earlier]\n"
      "\n"
      "Every section runs by default; a section flag runs that one only. The recordings are read\n"
      "from DATA_DIR, else $TRAVERSE_DATA, else ../shared/data beside the checkout; a section\n"
      "whose folder is absent says so and is skipped (the simulated walks need none). The run\n"
      "ends with the scoreboard: each figure beside its target (all targets are upper bounds)\n"
      "and the worst ratio of figure to target.\n"
      "\n"
      "sections:\n"
      "  ipin2023-t3      IPIN 2023 Track 3 (13 logs): the first landmark known, the horizontal\n"
      "                   error at every other landmark's time, +15 m where the floor is wrong;\n"
      "                   P75 pooled and per half. By default both modes: post (target pooled\n"
      "                   <= 3.0 m) and real time (target <= 3.3 m on each half).\n"
      "                     half A: %s\n"
      "                     half B: %s\n"
      "  msil2020-site1   Microsoft Indoor Location 2020, site 1 (208 walks, phones held flat):\n"
      "                   the first waypoint known, the error at every other waypoint, P75 per\n"
      "                   floor (the halves, target 3.3 m each) and pooled (target 3.0 m), post;\n"
      "                   with --realtime, real time (no target). Also the walked/surveyed\n"
      "                   distance of each leg and its heading error (median and bias).\n"
      "  ipin21-hcu       the HafenCity figure eight: first waypoint known, P75 at the waypoints\n"
      "                   (a reference, no target).\n"
      "  oxford-steps     step counts on six placements against the truth and the recorded\n"
      "                   peers; max |error| per half, target 1 %% each.\n"
      "                     half A: %s\n"
      "                     half B: %s\n"
      "  sensorlogger     the Sensor Logger exports in sensorlogger-sample/*-<N>-steps-*, read\n"
      "                   as an uploaded zip, mode post: |steps - N|, target 2 steps each.\n"
      "  sim              simulated walks: motion-type share wrong (target 5 %%, belt and hand)\n"
      "                   and altitude error at the end of three walks (target 0.3 m each);\n"
      "                   the late-control-point walk, post: the largest step-to-step altitude\n"
      "                   change the walk did not make (target 1 m); every simulated walk with\n"
      "                   GNSS: RMS error at the fixes' times over the fixes' own, post (target\n"
      "                   0.7 each), real time beside it.\n"
      "\n"
      "options:\n"
      "  --post, --realtime  IPIN in that mode only (--realtime also runs HCU in real time)\n"
      "  --only SUBSTRING    IPIN: only the files whose name contains it (no scoreboard figures)\n"
      "  --last-known        IPIN post-processing variant: first and last landmarks known\n"
      "  --grid-azimuth DEG  IPIN: give the engine the building's wall azimuth (the museum's is\n"
      "                      69.5 deg: beyond the protocol, a separate figure)\n"
      "  --learn-grid        IPIN: each file gets the walls learnt from the other files\n"
      "  --learn-grid-earlier  the same from the files before it in name order only\n"
      "The IPIN variants (--last-known, the grid options) run one mode (post unless --realtime)\n"
      "and, like --only, record nothing on the scoreboard: the targets are the protocol's.\n"
      "TRAVERSE_BENCH_DUMP=DIR writes each IPIN and HCU walk as CSV for plotting.\n",
      kIpinSplit.a_label, kIpinSplit.b_label, kOxfordSplit.a_label, kOxfordSplit.b_label);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, only, which = "all";
  std::optional<traverse::engine::Mode> ipin_mode;  // none: both
  std::optional<double> grid;
  bool last_known = false;
  GridLearning learn_grid = GridLearning::none;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--grid-azimuth" && i + 1 < argc)
      grid = std::atof(argv[++i]);
    else if (a == "--learn-grid")
      learn_grid = GridLearning::others;
    else if (a == "--learn-grid-earlier")
      learn_grid = GridLearning::earlier;
    else if (a == "--last-known")
      last_known = true;
    else if (a == "--realtime")
      ipin_mode = traverse::engine::Mode::realtime;
    else if (a == "--post")
      ipin_mode = traverse::engine::Mode::post;
    else if (a == "--ipin" || a == "--oxford" || a == "--hcu" || a == "--sim" ||
             a == "--sensorlogger" || a == "--msil")
      which = a.substr(2);
    else if (a == "-h" || a == "--help") {
      print_help();
      return 0;
    } else if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "accuracy_bench: unknown option %s (see --help)\n", a.c_str());
      return 2;
    } else
      dir = a;
  }
  if (dir.empty()) {
    if (const char* env = std::getenv("TRAVERSE_DATA"); env && *env)
      dir = env;
    else
      dir = std::string(TRAVERSE_SOURCE_DIR) + "/../shared/data";
  }
  if (!std::filesystem::is_directory(dir))
    std::printf("accuracy_bench: no data directory %s: the recordings' sections are skipped\n",
                dir.c_str());
  const bool realtime = ipin_mode == traverse::engine::Mode::realtime;
  // The variants answer one question in one mode, as before; the protocol is judged in both.
  if (!ipin_mode && (last_known || grid || learn_grid != GridLearning::none))
    ipin_mode = traverse::engine::Mode::post;
  const auto run = [&](const char* section) { return which == "all" || which == section; };
  int rc = 0;
  if (run("ipin"))
    for (const auto mode : {traverse::engine::Mode::post, traverse::engine::Mode::realtime})
      if (!ipin_mode || *ipin_mode == mode)
        rc |= run_ipin_bench(dir, only, mode == traverse::engine::Mode::realtime, grid, last_known,
                             learn_grid);
  if (run("msil")) rc |= run_msil_bench(dir, realtime);
  if (run("hcu")) rc |= run_hcu_bench(dir, realtime);
  if (run("oxford")) rc |= run_oxford_bench(dir);
  if (run("sensorlogger")) rc |= run_sensorlogger_bench(dir);
  if (run("sim")) rc |= run_sim_bench();
  if (run("sim")) rc |= run_altitude_datum_bench();
  if (run("sim")) rc |= run_gnss_sim_bench();
  print_scoreboard();
  return rc;
}
