#pragma once
// traverse-session/1: the native upload, one JSON object with columnar streams (formats.md §1).
#include <string>
#include <string_view>

#include "api/parse_error.hpp"
#include "api/parsed_session.hpp"

namespace traverse::api {

inline constexpr std::string_view kNativeFormat = "traverse-session/1";

// Parses and checks structure, types and metadata ranges; physics (monotonic time, gaps) is left
// to engine validation. Throws ParseError naming line, member path and what was found. Unknown
// members of the document, device, subject and control points are ignored with a note; unknown
// streams, stream fields and calibration members are errors (never drop a sensor silently).
ParsedSession parse_native_session(std::string_view bytes);

// Writes a session that parse_native_session reads back bit-identically (shortest round-trip
// doubles; NaN in optional GNSS fields as null). Throws std::invalid_argument for what the
// format cannot carry: columns of unequal length, NaN or infinity in a required field, an
// unknown placement or forward axis.
std::string write_native_session(const engine::Session& session);

}  // namespace traverse::api
