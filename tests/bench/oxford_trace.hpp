#pragma once
// The Oxford step-counter validation traces (../shared/data/oxford-steps, CC BY 4.0): CSV without
// header, `timestamp_ns, ax, ay, az, steps_algo, steps_truth, steps_hw`; the step columns are
// cumulative counts (0 where not recorded). Shared by the accuracy benchmark and the unit test.
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/step_detector.hpp"

namespace traverse::testing {

struct OxfordTrace {
  std::string name;  // placement, from the file name: hand, frontpocket, ...
  std::vector<double> t, ax, ay, az;
  long truth_steps = 0, algo_steps = 0, hw_steps = 0;  // final cumulative counts
};

inline OxfordTrace read_oxford_trace(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  OxfordTrace trace;
  const std::string stem = path.stem().string();  // user1_hand_1506421989895
  const auto a = stem.find('_'), b = stem.rfind('_');
  trace.name = a != std::string::npos && b > a ? stem.substr(a + 1, b - a - 1) : stem;

  std::string line;
  long line_no = 0;
  long t0_ns = 0, last_ns = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::string_view rest(line);
    double values[7] = {};
    long t_ns = 0;
    for (int field = 0; field < 7; ++field) {
      const auto comma = rest.find(',');
      const std::string_view cell = rest.substr(0, comma);
      const char* first = cell.data();
      const char* last = first + cell.size();
      const auto where =
          path.string() + ":" + std::to_string(line_no) + ": field " + std::to_string(field + 1);
      std::from_chars_result r{};
      if (field == 0) {
        r = std::from_chars(first, last, t_ns);
      } else {
        r = std::from_chars(first, last, values[field]);
      }
      if (r.ec != std::errc() || r.ptr != last)
        throw std::runtime_error(where + ": expected a number, found '" + std::string(cell) + "'");
      if (field < 6 && comma == std::string_view::npos)
        throw std::runtime_error(where + ": expected 7 comma-separated fields, found " +
                                 std::to_string(field + 1));
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    }
    if (trace.t.empty()) {
      t0_ns = t_ns;
    } else if (t_ns == last_ns) {
      continue;  // the recorder repeats a record now and then (armband, neck pouch)
    } else if (t_ns < last_ns) {
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                               ": timestamp goes back from " + std::to_string(last_ns) + " ns to " +
                               std::to_string(t_ns) + " ns");
    }
    last_ns = t_ns;
    const double t = static_cast<double>(t_ns - t0_ns) * 1e-9;
    trace.t.push_back(t);
    trace.ax.push_back(values[1]);
    trace.ay.push_back(values[2]);
    trace.az.push_back(values[3]);
    trace.algo_steps = static_cast<long>(values[4]);
    trace.truth_steps = static_cast<long>(values[5]);
    trace.hw_steps = static_cast<long>(values[6]);
  }
  if (trace.t.empty()) throw std::runtime_error(path.string() + ": no samples");
  return trace;
}

// The Oxford traces in `dir`, sorted by file name; empty when the folder is missing.
inline std::vector<std::filesystem::path> oxford_trace_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(dir)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".csv") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

inline std::vector<engine::StepEvent> detect_steps(const OxfordTrace& trace,
                                                   engine::StepDetectorSettings settings = {}) {
  engine::StepDetector detector(settings);
  std::vector<engine::StepEvent> steps;
  for (std::size_t i = 0; i < trace.t.size(); ++i) {
    detector.update(trace.t[i], trace.ax[i], trace.ay[i], trace.az[i]);
    for (const engine::StepEvent& e : detector.take_steps()) steps.push_back(e);
  }
  detector.finish();
  for (const engine::StepEvent& e : detector.take_steps()) steps.push_back(e);
  return steps;
}

}  // namespace traverse::testing
