// How fast uploads are read: the native format must take a 50 MB session in well under a second
// (goal ≥ 200 MB/s on one core), GetSensorData text ≥ 100 MB/s.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <vector>

#include "api/getsensordata.hpp"
#include "api/native_session.hpp"
#include "tests/bench/speed.hpp"
#include "tests/data_dir.hpp"

namespace {

// Median wall time of `runs` calls.
double median_seconds(int runs, const std::function<void()>& work) {
  std::vector<double> seconds;
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds[seconds.size() / 2];
}

void report(const char* what, std::size_t bytes, double seconds) {
  std::printf("%-34s %7.1f MB  median %.3f s  %7.0f MB/s\n", what, static_cast<double>(bytes) / 1e6,
              seconds, static_cast<double>(bytes) / 1e6 / seconds);
}

// 100 Hz accelerometer, gyroscope and magnetometer with full-precision noisy values, as the
// simulator writes them; 250 000 samples (~42 min) make about 50 MB.
traverse::engine::Session synthetic_session(std::size_t samples) {
  traverse::engine::Session s;
  s.device = {"bench", "synthetic", traverse::engine::DevicePlacement::belt, "-z"};
  s.t0_unix = 1795167000.0;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 1);
  const struct {
    traverse::engine::Vec3Series* series;
    double x, y, z, scale;
  } streams[] = {{&s.accelerometer, 0.3, 9.81, 0.5, 1.5},
                 {&s.gyroscope, 0, 0, 0, 0.2},
                 {&s.magnetometer, 20, -5, -42, 2}};
  for (const auto& st : streams) {
    auto& v = *st.series;
    for (std::size_t i = 0; i < samples; ++i) {
      v.t.push_back(static_cast<double>(i) * 0.01);
      v.x.push_back(st.x + st.scale * noise(rng));
      v.y.push_back(st.y + st.scale * noise(rng));
      v.z.push_back(st.z + st.scale * noise(rng));
    }
  }
  return s;
}

}  // namespace

void run_parse_speed_bench() {
  constexpr int kRuns = 5;
  const traverse::engine::Session session = synthetic_session(250000);
  std::string native;
  const double write_s =
      median_seconds(kRuns, [&] { native = traverse::api::write_native_session(session); });
  report("write native (traverse-session/1)", native.size(), write_s);
  std::size_t samples = 0;
  const double parse_s = median_seconds(kRuns, [&] {
    samples = traverse::api::parse_native_session(native).session.accelerometer.size();
  });
  report("parse native (traverse-session/1)", native.size(), parse_s);
  if (samples != session.accelerometer.size()) std::printf("  (sample count differs!)\n");

  const auto dir = traverse::testing::shared_data_dir();
  if (!dir || !std::filesystem::is_directory(*dir / "ipin2023-t3")) {
    std::printf("parse getsensordata: skipped (no shared data; set TRAVERSE_DATA)\n");
    return;
  }
  std::string logs;
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(*dir / "ipin2023-t3")) {
    if (!entry.path().filename().string().starts_with("IPIN2023_T3_")) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    logs += buffer.str();
    if (!logs.empty() && logs.back() != '\n') logs += '\n';
    ++files;
  }
  const double gsd_s = median_seconds(kRuns, [&] { traverse::api::parse_getsensordata(logs); });
  char what[64];
  std::snprintf(what, sizeof what, "parse getsensordata (%zu logs)", files);
  report(what, logs.size(), gsd_s);
}
