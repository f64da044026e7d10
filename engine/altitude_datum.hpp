#pragma once
// Which height an altitude is counted from. The barometer measures only changes (seed §6): until
// a known height ties it down, a walk's altitude is relative to its start. A control point's
// `alt` is a height above the WGS84 ellipsoid, the datum of its latitude and longitude and of
// the GNSS heights (openapi.yaml); once the walk has passed one, its altitude is absolute in that
// datum. The barometer's pressure altitude is never used as an absolute height: the weather
// moves it by ±80 m (±10 hPa) against the standard atmosphere.
//
// A walk mixing the two datums is not a climb where they change: real time cannot do better
// (the steps before the known point are already out), post-processing places the whole walk in
// the absolute datum (one_altitude_datum).
#include <string_view>
#include <vector>

namespace traverse::engine {

enum class AltitudeDatum { start, ellipsoid };
std::string_view to_string(AltitudeDatum d);

struct Step;

// Post-processing: every step still relative to the start gets the height of the start above
// the ellipsoid, start_height_m (the offset the known height gave the later steps), so that the
// walk has one datum and its profile no jump. Nothing changes without a known height (NaN).
void one_altitude_datum(std::vector<Step>& steps, double start_height_m);

}  // namespace traverse::engine
