// The trajectory GeoJSON stays a readable document whatever the numbers it is given.
#include <gtest/gtest.h>
#include <simdjson.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/geojson.hpp"

namespace {

using traverse::api::TrajectoryInfo;
using traverse::api::write_trajectory_geojson;

struct OneStep {
  traverse::engine::Session session;
  traverse::engine::EngineSummary summary;
  std::vector<traverse::engine::Step> steps{1};
  traverse::geo::Placement placement;

  OneStep() {
    placement.georeferenced = true;
    placement.crs = "EPSG:4326";
    placement.start.x = 6.6323, placement.start.y = 46.5197;
    placement.steps.push_back(placement.start);
  }
  std::string write() {
    TrajectoryInfo info;
    info.session = &session;
    info.summary = &summary;
    info.steps = &steps;
    info.placement = &placement;
    return write_trajectory_geojson(info);
  }
};

TEST(TrajectoryGeoJson, AnAltitudeTooLongForTheBufferIsWrittenWhole) {
  OneStep w;
  w.steps[0].altitude_m = -1e300;  // 300 digits in fixed notation: more than one buffer's worth
  const std::string doc = w.write();
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  ASSERT_EQ(parser.parse(doc).get(root), simdjson::SUCCESS) << doc.substr(0, 400);
  const double z = root["features"].at(0)["geometry"]["coordinates"].at(2).get_double();
  EXPECT_EQ(z, -1e300);
}

TEST(TrajectoryGeoJson, ANonFinitePositionIsAnErrorNotNan) {
  OneStep w;
  w.placement.steps[0].y = NAN;
  EXPECT_THROW(w.write(), std::runtime_error);
}

}  // namespace
