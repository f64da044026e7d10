#pragma once
// Which pages of features are written as they are read (Response::stream) instead of being made
// whole: only large ones, so that the pages GIS clients ask for again and again (a thousand
// steps, a map view) stay whole and cacheable, while a page of ten thousand features or of long
// trajectories never sits in memory at once.
#include <cstddef>
#include <cstdint>

#include "db/feature_query.hpp"

namespace traverse::server {

inline constexpr std::size_t kStreamPartBytes = 256 * 1024;  // one write onto the socket

inline bool worth_streaming(const db::FeatureSchema& s, std::int64_t rows) {
  // A trajectory is a line of thousands of positions; a step, a point with a few properties.
  return rows > (s.geometry == db::GeometryKind::line_string_z ? 50 : 2000);
}

}  // namespace traverse::server
