#pragma once
// The accuracy benchmarks: each prints its figures and returns a process exit code (0 = ran).
// `data_dir` is the shared recordings folder (../shared/data or $TRAVERSE_DATA).
#include <filesystem>
#include <string>
#include <vector>

// Step counts on the Oxford validation traces against ground truth and the recorded peers.
int run_oxford_bench(const std::string& data_dir);

// The IPIN 2021 HafenCity University figure eight (ipin21-hcu): error at the waypoints with the
// first one known.
int run_hcu_bench(const std::string& data_dir, bool realtime);

// Simulated walks with known truth: motion-type confusion and altitude errors.
int run_sim_bench();

// Microsoft Indoor Location 2020, site 1: error at the waypoints with the first one known, per
// floor (the two halves) and pooled.
int run_msil_bench(const std::string& data_dir, bool realtime);

// Step counts on the Sensor Logger exports whose folder names give the truth ("…-28-steps-…").
int run_sensorlogger_bench(const std::string& data_dir);

// A file's whole contents (empty when it cannot be read).
std::string read_bytes(const std::filesystem::path& path);

// The p-th percentile, linear between ranks (NaN for no values).
double percentile(std::vector<double> values, double p);

namespace traverse::engine {
struct Step;
}
// Metres east and north of the walk's start; a reference point (landmark, waypoint) at time t.
struct EastNorth {
  double e_m = 0, n_m = 0;
};
struct ReferencePoint {
  double t = 0, e_m = 0, n_m = 0;
};
// With TRAVERSE_BENCH_DUMP=DIR set, writes DIR/NAME.csv: the steps (at `step_positions`) and the
// reference points, for plotting while tuning.
void dump_walk(const std::string& name, const std::vector<traverse::engine::Step>& steps,
               const std::vector<EastNorth>& step_positions,
               const std::vector<ReferencePoint>& references);
