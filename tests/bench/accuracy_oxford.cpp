// Step counting on the Oxford validation traces: ours against the ground truth and against the
// two peers recorded in the files (the dataset authors' algorithm, the phone's hardware counter).
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"
#include "tests/bench/accuracy_split.hpp"

#include "engine/engine.hpp"
#include "tests/bench/oxford_trace.hpp"

namespace {

double error_pct(long count, long truth) {
  return truth > 0 ? 100.0 * static_cast<double>(count - truth) / static_cast<double>(truth) : NAN;
}

// A peer column that was never recorded is all zeros: print n/a rather than −100 %.
void print_peer(long count, long truth) {
  if (count == 0)
    std::printf("  %6s %8s", "n/a", "");
  else
    std::printf("  %6ld %+7.2f%%", count, error_pct(count, truth));
}

}  // namespace

int run_oxford_bench(const std::string& data_dir) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(data_dir) / "oxford-steps";
  const auto files = traverse::testing::oxford_trace_files(dir);
  if (files.empty()) {
    std::printf("\noxford-steps: no traces in %s, skipped\n", dir.string().c_str());
    return 0;
  }
  std::printf("\nOxford step counting (%s)\n", dir.string().c_str());
  std::printf("%-12s %6s  %6s %8s  %6s %8s  %6s %8s  %8s\n", "trace", "truth", "ours", "err",
              "algo", "err", "hw", "err", "max|err|");
  long truth = 0, ours = 0, algo = 0, hw = 0, hw_truth = 0;
  double worst = 0, worst_a = 0, worst_b = 0;
  for (const auto& file : files) {
    try {
      const auto trace = traverse::testing::read_oxford_trace(file);
      // Through the whole engine, as `traverse reconstruct` would: an accelerometer-only session.
      traverse::engine::Session session;
      session.accelerometer.t = trace.t;
      session.accelerometer.x = trace.ax;
      session.accelerometer.y = trace.ay;
      session.accelerometer.z = trace.az;
      const auto r = traverse::engine::reconstruct(session, traverse::engine::config_for(session));
      const long n = static_cast<long>(r.steps.size());
      const double err = error_pct(n, trace.truth_steps);
      worst = std::max(worst, std::abs(err));
      const Half half = half_of(trace.name, kOxfordSplit);
      if (half != Half::none) {
        double& w = half == Half::a ? worst_a : worst_b;
        w = std::max(w, std::abs(err));
      }
      std::printf("%-12s %6ld  %6ld %+7.2f%%", trace.name.c_str(), trace.truth_steps, n, err);
      print_peer(trace.algo_steps, trace.truth_steps);
      print_peer(trace.hw_steps, trace.truth_steps);
      std::printf("\n");
      truth += trace.truth_steps;
      ours += n;
      algo += trace.algo_steps;
      if (trace.hw_steps > 0) {
        hw += trace.hw_steps;
        hw_truth += trace.truth_steps;
      }
    } catch (const std::exception& e) {
      std::printf("%s: %s\n", file.filename().string().c_str(), e.what());
      return 1;
    }
  }
  std::printf("%-12s %6ld  %6ld %+7.2f%%", "pooled", truth, ours, error_pct(ours, truth));
  print_peer(algo, truth);
  print_peer(hw, hw_truth);
  std::printf("  %7.2f%%\n", worst);
  std::printf("half A (%s): max |err| %.2f %%; half B (%s): max |err| %.2f %% (target 1 %%)\n",
              kOxfordSplit.a_label, worst_a, kOxfordSplit.b_label, worst_b);
  // Each half must hold on its own: a count tuned on the first three placements has to carry to
  // the other three.
  record_figure({"oxford-steps half A", "max |error| of a trace", worst_a, 1.0, "%"});
  record_figure({"oxford-steps half B", "max |error| of a trace", worst_b, 1.0, "%"});
  record_figure({"oxford-steps pooled", "max |error| of a trace", worst, NAN, "%"});
  return 0;
}
