// An upload's bytes through what POST /sessions and `traverse reconstruct` do with them: format
// detection and parsing, validation, then (when the session is small enough to keep the fuzzer
// fast) the engine in both modes and the trajectory GeoJSON. Only ParseError may escape a
// parser; anything else (a crash, a sanitizer report, another exception) is a finding.
#include <cstdint>
#include <string_view>

#include "api/geojson.hpp"
#include "api/parse_error.hpp"
#include "api/session_format.hpp"
#include "engine/engine.hpp"
#include "engine/validation.hpp"
#include "geo/reconstruct_walk.hpp"

using namespace traverse;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  api::ParsedSession parsed;
  try {
    parsed = api::parse_session(bytes, "auto");
  } catch (const api::ParseError&) {
    return 0;
  }
  engine::Session& s = parsed.session;
  if (!validate(s).usable()) return 0;
  // A few thousand samples over at most ten minutes: enough for steps, GNSS and floors.
  if (s.accelerometer.size() > 4000 || s.accelerometer.empty() ||
      s.accelerometer.t.back() - s.accelerometer.t.front() > 600)
    return 0;
  for (const engine::Mode mode : {engine::Mode::realtime, engine::Mode::post}) {
    geo::WalkOptions options;
    options.mode = mode;
    const geo::PlacedWalk walk = geo::reconstruct_walk(s, options);
    const engine::Reconstruction& r = walk.reconstruction;
    api::TrajectoryInfo info{&s, &r.summary, &r.steps, &walk.placement, mode, &r.fixes};
    (void)api::write_trajectory_geojson(info);
  }
  return 0;
}
