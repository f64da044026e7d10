#pragma once
// One wording for simdjson's failures, shared by the three JSON readers (native sessions,
// Sensor Logger's export and its push messages), and a position for the failures of simdjson's
// first pass, which it reports without one.
#include <simdjson.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "api/parse_error.hpp"

namespace traverse::api {

// "malformed JSON: a string is not closed"; `top` names the document's top level ("object",
// "array", "message") for the empty and trailing-content cases.
std::string json_error_text(simdjson::error_code e, std::string_view top);

// Byte offset of what simdjson's first pass rejected (an unclosed string, invalid UTF-8, an
// unescaped control character), when it can be found; nullopt otherwise.
std::optional<std::size_t> locate_stage1_error(std::string_view bytes, simdjson::error_code e);

// The complaint for a document simdjson would not start to iterate, with its line when found.
ParseError stage1_error(std::string_view bytes, simdjson::error_code e, std::string_view top);

}  // namespace traverse::api
