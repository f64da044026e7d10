#include "engine/altitude_datum.hpp"

#include <cmath>

#include "engine/step.hpp"

namespace traverse::engine {

std::string_view to_string(AltitudeDatum d) {
  return d == AltitudeDatum::ellipsoid ? "ellipsoid" : "start";
}

void one_altitude_datum(std::vector<Step>& steps, double start_height_m) {
  if (!std::isfinite(start_height_m)) return;
  for (Step& s : steps) {
    if (s.altitude_datum != AltitudeDatum::start) continue;
    s.altitude_m += start_height_m;
    s.altitude_datum = AltitudeDatum::ellipsoid;
  }
}

}  // namespace traverse::engine
