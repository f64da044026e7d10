// Step counts on the Oxford validation traces (../shared/data/oxford-steps): within 2 % of the
// ground truth on every placement, with one set of settings for all.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/bench/oxford_trace.hpp"
#include "tests/data_dir.hpp"

namespace traverse::engine {
namespace {

TEST(StepOxford, EveryPlacementWithinTwoPercent) {
  const auto data = testing::shared_data_dir();
  if (!data) GTEST_SKIP() << "shared data not found (set TRAVERSE_DATA or add ../shared/data)";
  const auto files = testing::oxford_trace_files(*data / "oxford-steps");
  if (files.empty()) GTEST_SKIP() << "no traces in " << (*data / "oxford-steps").string();
  EXPECT_EQ(files.size(), 6u);
  for (const auto& file : files) {
    const testing::OxfordTrace trace = testing::read_oxford_trace(file);
    ASSERT_GT(trace.truth_steps, 100) << file;
    const auto steps = testing::detect_steps(trace);
    const double n = static_cast<double>(steps.size());
    const double truth = static_cast<double>(trace.truth_steps);
    EXPECT_LE(std::abs(n - truth) / truth, 0.02)
        << trace.name << ": " << steps.size() << " steps, truth " << trace.truth_steps;
    for (std::size_t i = 1; i < steps.size(); ++i) ASSERT_GT(steps[i].t, steps[i - 1].t);
  }
}

TEST(StepOxford, MalformedLineIsAPreciseError) {
  const auto path = std::filesystem::temp_directory_path() / "traverse_oxford_bad.csv";
  {
    std::ofstream out(path);
    out << "1000000000,0.1,9.8,0.2,0,0,0\n1010000000,0.1,abc,0.2,0,0,0\n";
  }
  try {
    testing::read_oxford_trace(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(":2: field 3"), std::string::npos) << what;
    EXPECT_NE(what.find("'abc'"), std::string::npos) << what;
  }
  {
    std::ofstream out(path);
    out << "1000000000,0.1,9.8,0.2,0,0,0\n900000000,0.1,9.8,0.2,0,0,0\n";
  }
  EXPECT_THROW(testing::read_oxford_trace(path), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace traverse::engine
