// Step counts on the real Sensor Logger exports (../shared/data/sensorlogger-sample): each folder
// named "…-<N>-steps-…" holds one walk of N steps. The folder is zipped as the app exports it
// and read by the server's own entry point, so the figure is what a user uploading it would see.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "api/session_format.hpp"
#include "api/zip_writer.hpp"
#include "engine/engine.hpp"
#include "tests/bench/accuracy.hpp"
#include "tests/bench/accuracy_scoreboard.hpp"

namespace {

namespace fs = std::filesystem;

// N from "inpocket-28-steps-Ido"; none when the name states no count.
std::optional<int> truth_steps(const std::string& name) {
  const auto end = name.find("-steps");
  if (end == std::string::npos || end == 0) return std::nullopt;
  const auto dash = name.rfind('-', end - 1);
  const std::size_t begin = dash == std::string::npos ? 0 : dash + 1;
  const std::string digits = name.substr(begin, end - begin);
  if (digits.empty() || digits.size() > 6 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return std::stoi(digits);
}

// The folder as the app's zip export: its files inside one top-level folder. Stored rather than
// deflated: the reader is the same, and the bench stays quick.
std::string zipped(const fs::path& folder) {
  traverse::api::ZipWriter zip;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files)
    zip.add(folder.filename().string() + "/" + f.filename().string(), read_bytes(f),
            traverse::api::ZipWriter::Method::stored);
  return zip.finish();
}

}  // namespace

int run_sensorlogger_bench(const std::string& data_dir) {
  const fs::path dir = fs::path(data_dir) / "sensorlogger-sample";
  std::vector<std::pair<fs::path, int>> walks;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (const auto n = truth_steps(e.path().filename().string()); e.is_directory() && n)
        walks.emplace_back(e.path(), *n);
  if (walks.empty()) {
    std::printf("\nsensorlogger-sample: no <name>-<N>-steps folders in %s, skipped\n",
                dir.string().c_str());
    return 0;
  }
  std::sort(walks.begin(), walks.end());
  std::printf("\nSensor Logger exports, step counts, mode post (truth from the folder name)\n");
  std::printf("%-28s %6s %6s %6s %8s\n", "walk", "steps", "truth", "error", "handled");
  int rc = 0;
  for (const auto& [folder, truth] : walks) {
    const std::string name = folder.filename().string();
    try {
      const traverse::engine::Session s = traverse::api::parse_session(zipped(folder)).session;
      const auto r = traverse::engine::reconstruct(s, traverse::engine::config_for(s),
                                                   traverse::engine::Mode::post);
      const int steps = r.summary.steps;
      // Strides taken for the phone being handled are the failure this figure watches for.
      std::printf("%-28s %6d %6d %+6d %8d\n", name.c_str(), steps, truth, steps - truth,
                  r.summary.steps_while_handled);
      record_figure({"sensorlogger " + name, "|steps - truth|",
                     static_cast<double>(std::abs(steps - truth)), 2.0, "steps"});
    } catch (const std::exception& e) {
      std::printf("%-28s %s\n", name.c_str(), e.what());
      record_figure({"sensorlogger " + name, "|steps - truth|", INFINITY, 2.0, "steps"});
      rc = 1;
    }
  }
  std::printf("target: each walk within 2 steps\n");
  return rc;
}
