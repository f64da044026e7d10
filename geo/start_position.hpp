#pragma once
// Where a session starts on the Earth before it is reconstructed: what the Earth's field
// (declination) and the building's learnt walls are looked up by.
#include <limits>
#include <optional>

#include "engine/session.hpp"

namespace traverse::geo {

struct StartPosition {
  double lat_deg = 0, lon_deg = 0, height_m = 0;  // height 0 when not known
  double t = 0;                                   // session time of the point or fix
};

// A fix that can place a session: a position on the Earth, reported within `max_h_acc_m` (any
// accuracy, even none reported, when the bound is infinite).
bool places(double lat_deg, double lon_deg, double h_acc_m,
            double max_h_acc_m = std::numeric_limits<double>::infinity());

// The session's earliest control point, else its first GNSS fix that places() it; nullopt for a
// walk in its own local frame.
std::optional<StartPosition> start_position(
    const engine::Session& session, double max_h_acc_m = std::numeric_limits<double>::infinity());

}  // namespace traverse::geo
