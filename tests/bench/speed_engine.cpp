// Reconstruction throughput: IMU samples (accelerometer + gyroscope + magnetometer) per second
// through the incremental core, on one core, for a simulated 20-minute walk.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "engine/engine.hpp"
#include "sim/simulator.hpp"
#include "tests/bench/speed.hpp"

void run_engine_speed_bench() {
  const auto sim = traverse::sim::simulate("intermittent-gnss");
  const auto& s = sim.session;
  const double samples =
      static_cast<double>(s.accelerometer.size() + s.gyroscope.size() + s.magnetometer.size());
  const traverse::engine::EngineConfig full = traverse::engine::config_for(s);
  traverse::engine::EngineConfig without_motion = full;
  without_motion.motion_patterns = false;
  struct Variant {
    const char* name;
    const traverse::engine::EngineConfig* config;
    traverse::engine::Mode mode;
  };
  for (const Variant v : {Variant{"realtime", &full, traverse::engine::Mode::realtime},
                          Variant{"post", &full, traverse::engine::Mode::post},
                          Variant{"realtime, motion patterns off", &without_motion,
                                  traverse::engine::Mode::realtime}}) {
    const auto& config = *v.config;
    const auto mode = v.mode;
    std::vector<double> rates;
    int steps = 0;
    for (int run = 0; run < 7; ++run) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = traverse::engine::reconstruct(s, config, mode);
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rates.push_back(samples / dt);
      steps = r.summary.steps;
    }
    std::sort(rates.begin(), rates.end());
    if (v.mode == traverse::engine::Mode::realtime && v.config == &full) {
      std::vector<double> latency;
      const auto r = traverse::engine::reconstruct(s, config, mode);
      for (const auto& st : r.steps) latency.push_back(st.latency_s);
      std::sort(latency.begin(), latency.end());
      if (!latency.empty())
        std::printf(
            "decision latency after the foot strike: median %.2f s, 95th percentile %.2f s, "
            "max %.2f s over %zu steps\n",
            latency[latency.size() / 2], latency[latency.size() * 95 / 100], latency.back(),
            latency.size());
    }
    std::printf(
        "engine, %-29s: %.0f IMU samples (%d steps, %.0f s walk) -> median %.2f M samples/s "
        "(min %.2f, max %.2f) over %zu runs, one core\n",
        v.name, samples, steps, s.accelerometer.t.back(), rates[rates.size() / 2] / 1e6,
        rates.front() / 1e6, rates.back() / 1e6, rates.size());
  }
}
