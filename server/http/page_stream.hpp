#pragma once
// Which pages of features are written as they are read (Response::stream) instead of being made
// whole: only large ones, so that the pages GIS clients ask for again and again (a thousand
// steps, a map view) stay whole and cacheable, while a page of ten thousand features or of long
// trajectories never sits in memory at once.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "db/feature_reader.hpp"

namespace traverse::server {

inline constexpr std::size_t kStreamPartBytes = 256 * 1024;  // one write onto the socket

inline bool worth_streaming(const db::FeatureSchema& s, std::int64_t rows) {
  // A trajectory is a line of thousands of positions; a step, a point with a few properties.
  return rows > (s.geometry == db::GeometryKind::line_string_z ? 50 : 2000);
}

using AppendRow = std::function<void(std::string& out, const db::FeatureRow& row)>;
using AppendTail = std::function<void(std::string& out)>;

// The Response::stream of a page: `head`, then each row of the cursor as `row` appends it, then
// what `tail` appends; in parts of about kStreamPartBytes. The cursor (and its snapshot) lives
// as long as the body does.
std::function<bool(std::string&)> page_body(std::string head,
                                            std::unique_ptr<db::FeatureCursor> cursor,
                                            AppendRow row, AppendTail tail);

}  // namespace traverse::server
