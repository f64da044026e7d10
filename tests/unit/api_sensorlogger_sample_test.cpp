// The real Sensor Logger exports in ../shared/data (iPhone, 28 steps held in the hand, 28 with
// the phone in a trouser pocket), zipped here as the app would export them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "api/sensorlogger.hpp"
#include "api/session_format.hpp"
#include "api/zip_writer.hpp"
#include "engine/engine.hpp"
#include "tests/data_dir.hpp"
#include "tests/unit/api_sensorlogger_fixture.hpp"

namespace fs = std::filesystem;
using traverse::api::ParsedSession;

namespace {

std::optional<fs::path> sample_dir(const std::string& name = "inhand-28-steps-Ido") {
  const auto data = traverse::testing::shared_data_dir();
  if (!data) return std::nullopt;
  const fs::path p = *data / "sensorlogger-sample" / name;
  if (!fs::is_directory(p)) return std::nullopt;
  return p;
}

std::string zip_of(const std::string& name) {
  traverse::api::ZipWriter zip;
  for (const auto& entry : fs::directory_iterator(*sample_dir(name)))
    zip.add(name + "/" + entry.path().filename().string(),
            traverse::testing::read_text(entry.path()));
  return zip.finish();
}

std::size_t data_lines(const std::string& text) {
  std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines - 1;  // the header
}

struct Sample {
  std::string zip;
  std::map<std::string, std::string> files;
};

const Sample& sample() {
  static const Sample s = [] {
    Sample out;
    traverse::api::ZipWriter zip;
    for (const auto& entry : fs::directory_iterator(*sample_dir())) {
      const std::string name = entry.path().filename().string();
      out.files[name] = traverse::testing::read_text(entry.path());
      zip.add("inhand-28-steps-Ido/" + name, out.files[name]);
    }
    out.zip = zip.finish();
    return out;
  }();
  return s;
}

}  // namespace

TEST(SensorLoggerSample, ParsesTheRealExport) {
  if (!sample_dir()) GTEST_SKIP() << "no ../shared/data/sensorlogger-sample (set TRAVERSE_DATA)";
  const Sample& in = sample();
  const ParsedSession p = traverse::api::parse_session(in.zip);
  const auto& s = p.session;
  EXPECT_EQ(s.format, "sensorlogger-zip");
  EXPECT_EQ(s.accelerometer.size(), data_lines(in.files.at("Accelerometer.csv")));
  EXPECT_EQ(s.gyroscope.size(), data_lines(in.files.at("Gyroscope.csv")));
  EXPECT_EQ(s.barometer.size(), data_lines(in.files.at("Barometer.csv")));
  // Location.csv repeats one time stamp (two fixes at …209316900): the first is kept.
  EXPECT_EQ(s.gnss.size(), data_lines(in.files.at("Location.csv")) - 1);
  EXPECT_EQ(s.device.model, "iPhone");

  // t0 is the earliest time of all the files: the barometer's first sample.
  EXPECT_NEAR(*s.t0_unix, 1610458368.965251, 1e-6);
  EXPECT_NEAR(s.barometer.t.front(), 0.0, 1e-12);
  EXPECT_NEAR(s.accelerometer.t.front(), 1610458369.5529874 - 1610458368.965251, 1e-6);

  // Acceleration with gravity: |a| ≈ g, and Android's sign (the phone held up: +z, +y).
  std::vector<double> magnitude;
  double mean_z = 0, mean_y = 0;
  for (std::size_t i = 0; i < s.accelerometer.size(); ++i) {
    magnitude.push_back(
        std::hypot(s.accelerometer.x[i], s.accelerometer.y[i], s.accelerometer.z[i]));
    mean_z += s.accelerometer.z[i] / static_cast<double>(s.accelerometer.size());
    mean_y += s.accelerometer.y[i] / static_cast<double>(s.accelerometer.size());
  }
  std::nth_element(magnitude.begin(), magnitude.begin() + magnitude.size() / 2, magnitude.end());
  EXPECT_NEAR(magnitude[magnitude.size() / 2], 9.8, 0.3);
  EXPECT_GT(mean_z, 5.0);
  EXPECT_GT(mean_y, 1.0);

  auto has = [&](std::string_view text) {
    return std::any_of(p.notes.begin(), p.notes.end(),
                       [&](const std::string& n) { return n.find(text) != std::string::npos; });
  };
  // Not inflated: its size from the zip's directory.
  EXPECT_TRUE(has("not used: inhand-28-steps-Ido/Orientation.csv (276824 bytes)"));
  EXPECT_TRUE(has("platform iOS without"));
  // This app version stamped Location with another clock (~5.7 h after the motion sensors).
  EXPECT_TRUE(has("inhand-28-steps-Ido/Location.csv: its samples"));
  EXPECT_TRUE(has("Location.csv: dropped 1 records repeating"));
}

TEST(SensorLoggerSample, EngineCountsTheSteps) {
  // In the pocket the thigh turns the phone ≈ 1 rad a step: a swing, not handling
  // (engine/handling.hpp).
  for (const std::string name : {"inhand-28-steps-Ido", "inpocket-28-steps-Ido"}) {
    if (!sample_dir(name))
      GTEST_SKIP() << "no ../shared/data/sensorlogger-sample/" << name << " (set TRAVERSE_DATA)";
    const ParsedSession p = traverse::api::parse_sensorlogger_zip(zip_of(name));
    for (const auto mode : {traverse::engine::Mode::post, traverse::engine::Mode::realtime}) {
      const auto r =
          traverse::engine::reconstruct(p.session, traverse::engine::config_for(p.session), mode);
      std::printf("[ sample   ] engine steps on %s: %d (truth 28), %d while handled\n",
                  name.c_str(), r.summary.steps, r.summary.steps_while_handled);
      EXPECT_NEAR(r.summary.steps, 28, 2) << name;
    }
  }
}
