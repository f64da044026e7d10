#pragma once
// Which parser an upload needs, and the one entry point that picks it.
#include <string>
#include <string_view>

#include "api/parse_error.hpp"
#include "api/parsed_session.hpp"
#include "api/zip_reader.hpp"

namespace traverse::api {

// "native" (a JSON object), "getsensordata" (% header lines or RECORD;… lines),
// "sensorlogger-zip" (a zip archive: "PK\3\4") or "sensorlogger-json" (a JSON array whose first
// record has a "sensor" member). Throws ParseError "unrecognised format: …" describing what the
// first bytes look like.
std::string detect_format(std::string_view bytes);

// format: "auto", "native" (alias "traverse-session/1"), "getsensordata", "sensorlogger-zip",
// "sensorlogger-json" or "sensorlogger" (either of the two, by content). `budget`: what a zip
// export's entries may inflate to, together.
ParsedSession parse_session(std::string_view bytes, std::string_view format = "auto",
                            const InflateBudget& budget = {});

}  // namespace traverse::api
