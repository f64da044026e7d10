#include "api/json_errors.hpp"

namespace traverse::api {

std::string json_error_text(simdjson::error_code e, std::string_view top) {
  switch (e) {
    case simdjson::EMPTY:
      return "expected a JSON " + std::string(top) + ", found an empty document";
    case simdjson::TAPE_ERROR:
      return "malformed JSON: a missing or extra comma, colon, brace or bracket";
    case simdjson::INCOMPLETE_ARRAY_OR_OBJECT:
      return "malformed JSON: the input ends before every object and array is closed "
             "(truncated?)";
    case simdjson::UNCLOSED_STRING:
      return "malformed JSON: a string is not closed";
    case simdjson::STRING_ERROR:
      return "malformed JSON: an invalid string or escape";
    case simdjson::UNESCAPED_CHARS:
      return "malformed JSON: a control character (a byte below 0x20) that is not escaped "
             "(is this a binary file?)";
    case simdjson::UTF8_ERROR:
      return "malformed JSON: invalid UTF-8";
    case simdjson::T_ATOM_ERROR:
    case simdjson::F_ATOM_ERROR:
    case simdjson::N_ATOM_ERROR:
      return "malformed JSON: an unquoted word (expected a number, string, true, false or null)";
    case simdjson::NUMBER_ERROR:
      return "malformed JSON: a malformed number";
    case simdjson::DEPTH_ERROR:
      return "malformed JSON: nested too deeply";
    case simdjson::TRAILING_CONTENT:
      return "malformed JSON: content after the top-level " + std::string(top);
    default:
      return std::string("malformed JSON: ") + simdjson::error_message(e);
  }
}

namespace {

std::optional<std::size_t> first_invalid_utf8(std::string_view bytes) {
  for (std::size_t i = 0; i < bytes.size();) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    const std::size_t n = c < 0x80         ? 1
                          : (c >> 5) == 6  ? 2
                          : (c >> 4) == 14 ? 3
                          : (c >> 3) == 30 ? 4
                                           : 0;
    if (n == 0 || i + n > bytes.size() || (n == 2 && c < 0xc2)) return i;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(bytes[i + k]) >> 6) != 2) return i;
    const auto c1 = static_cast<unsigned char>(n > 1 ? bytes[i + 1] : 0);
    if ((c == 0xe0 && c1 < 0xa0) || (c == 0xed && c1 >= 0xa0) || (c == 0xf0 && c1 < 0x90) ||
        (c == 0xf4 && c1 >= 0x90) || c > 0xf4)
      return i;  // overlong, surrogate or beyond U+10FFFF
    i += n;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::size_t> locate_stage1_error(std::string_view bytes, simdjson::error_code e) {
  switch (e) {
    case simdjson::UNCLOSED_STRING: {
      std::optional<std::size_t> open;
      for (std::size_t i = 0; i < bytes.size(); ++i) {
        if (open && bytes[i] == '\\') {
          ++i;
        } else if (bytes[i] == '"') {
          open = open ? std::nullopt : std::optional<std::size_t>(i);
        }
      }
      return open;
    }
    case simdjson::UTF8_ERROR:
      return first_invalid_utf8(bytes);
    case simdjson::UNESCAPED_CHARS:
      // Outside strings only whitespace may be a control byte, inside none: the first other one
      // is the culprit either way.
      for (std::size_t i = 0; i < bytes.size(); ++i) {
        const auto c = static_cast<unsigned char>(bytes[i]);
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return i;
      }
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

ParseError stage1_error(std::string_view bytes, simdjson::error_code e, std::string_view top) {
  ParseLocation where;
  if (e == simdjson::EMPTY || bytes.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    where.line = 1;
    return ParseError(where, json_error_text(simdjson::EMPTY, top));
  }
  if (const auto offset = locate_stage1_error(bytes, e)) {
    where.byte_offset = *offset;
    where.line = line_of_offset(bytes, *offset);
  }
  return ParseError(where, json_error_text(e, top));
}

}  // namespace traverse::api
