#pragma once
// The IPIN 2023 Track 3 recordings under the shared data, each parsed into a session: the e2e tests
// that walk all of them share this loader.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "api/getsensordata.hpp"
#include "tests/data_dir.hpp"

namespace traverse::testing {

struct IpinRecording {
  std::string name;  // file name, e.g. IPIN2023_T3_TrainingTrial01_repetition01.txt
  engine::Session session;
};

// Empty when the recordings are absent: the caller skips.
inline std::vector<std::filesystem::path> ipin_recording_paths() {
  std::vector<std::filesystem::path> paths;
  const auto data = shared_data_dir();
  if (!data || !std::filesystem::is_directory(*data / "ipin2023-t3")) return paths;
  for (const auto& entry : std::filesystem::directory_iterator(*data / "ipin2023-t3")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("IPIN2023_T3_", 0) == 0 && entry.path().extension() == ".txt")
      paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

inline IpinRecording read_ipin_recording(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return {path.filename().string(), api::parse_getsensordata(ss.str()).session};
}

}  // namespace traverse::testing
