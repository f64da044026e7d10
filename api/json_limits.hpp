#pragma once
// Bounds on JSON taken from requests: how deep arrays and objects may nest, and how much of a
// submitted value an error message may quote. nlohmann::json's dump(), copy and comparison
// recurse once per level, so 100,000 nested '[' in a request body overflowed the stack when an
// error message dumped it; and quoting a submitted value whole makes the answer as large as it.
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "api/parse_error.hpp"

namespace traverse::api {

// No document the API takes nests more than five levels (a native session: object, streams,
// stream, column array, row); 64 leaves room for any client's wrapping.
inline constexpr std::size_t kMaxJsonDepth = 64;

// A ParseError (line and byte of the bracket that opens level max_depth + 1, naming the limit)
// when `text` nests arrays and objects deeper than `max_depth`; nullopt otherwise. One linear
// pass without recursion; brackets inside strings do not count. Call it before a parse whose
// result may be dumped, copied or compared (nlohmann::json), or, for simdjson, which does not
// check nesting on demand, once its first pass has accepted the text.
std::optional<ParseError> json_too_deep(std::string_view text,
                                        std::size_t max_depth = kMaxJsonDepth);

// A submitted value for an error message: compact JSON as dump() writes it, cut after
// `max_chars` characters with "…" (strings and member names are cut before they are
// serialised, so a huge one costs nothing). Iterative: no recursion whatever the nesting.
std::string json_excerpt(const nlohmann::json& value, std::size_t max_chars = 100);

// Text from a request (a member name, a parameter) cut the same way, at a UTF-8 boundary.
std::string text_excerpt(std::string_view text, std::size_t max_chars = 100);

}  // namespace traverse::api
