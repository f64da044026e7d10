// TRAVERSE_BENCH_DUMP=DIR: a benchmarked walk's steps and reference points as CSV, for plotting
// while tuning (one file per walk; nothing is written without the variable).
#include <cstdlib>
#include <fstream>

#include "engine/step.hpp"
#include "tests/bench/accuracy.hpp"

void dump_walk(const std::string& name, const std::vector<traverse::engine::Step>& steps,
               const std::vector<EastNorth>& step_positions,
               const std::vector<ReferencePoint>& references) {
  const char* dir = std::getenv("TRAVERSE_BENCH_DUMP");
  if (dir == nullptr) return;
  std::ofstream o(std::string(dir) + "/" + name + ".csv");
  o << "kind,t,e,n,azimuth,source,disturbed,length,compass,gyro,motion\n";
  for (std::size_t i = 0; i < steps.size() && i < step_positions.size(); ++i) {
    const auto& st = steps[i];
    o << "step," << st.t << "," << step_positions[i].e_m << "," << step_positions[i].n_m << ","
      << st.azimuth_deg << "," << to_string(st.azimuth_source) << "," << st.disturbed << ","
      << st.length_m << "," << st.compass_azimuth_deg << "," << st.gyro_azimuth_deg << ","
      << to_string(st.motion) << "\n";
  }
  for (const auto& r : references)
    o << "landmark," << r.t << "," << r.e_m << "," << r.n_m << ",0,,0,,,,\n";
}
