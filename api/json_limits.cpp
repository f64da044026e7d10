#include "api/json_limits.hpp"

#include <array>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

namespace traverse::api {
namespace {

using nlohmann::json;

// The bytes the depth scan stops at outside strings.
constexpr std::array<bool, 256> kStructural = [] {
  std::array<bool, 256> t{};
  for (const unsigned char c : {'"', '[', ']', '{', '}'}) t[c] = true;
  return t;
}();

// The longest prefix of `s` of at most `max` bytes that does not cut a UTF-8 sequence.
std::string_view utf8_prefix(std::string_view s, std::size_t max) {
  if (s.size() <= max) return s;
  std::size_t n = max;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n);
}

// A string as JSON, at most about `max` characters of it; the closing quote is left off when
// it was cut, so that the "…" added after reads as "the string goes on".
void append_string(std::string& out, std::string_view s, std::size_t max) {
  const std::string_view head = utf8_prefix(s, max);
  std::string quoted = json(std::string(head)).dump(-1, ' ', false, json::error_handler_t::replace);
  if (head.size() < s.size()) quoted.pop_back();
  out += quoted;
}

}  // namespace

std::optional<ParseError> json_too_deep(std::string_view text, std::size_t max_depth) {
  const char* const begin = text.data();
  const char* const end = begin + text.size();
  std::size_t depth = 0;
  for (const char* p = begin; p < end; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    if (!kStructural[c]) continue;
    if (c == '"') {
      // To the closing quote: the first one after an even run of backslashes.
      for (const char* from = p + 1;;) {
        const auto* q =
            static_cast<const char*>(std::memchr(from, '"', static_cast<std::size_t>(end - from)));
        if (q == nullptr) return std::nullopt;  // an unclosed string: the parser says so
        const char* b = q;
        while (b > from && b[-1] == '\\') --b;
        from = q + 1;
        if ((q - b) % 2 == 0) {
          p = q;
          break;
        }
      }
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        ParseLocation where;
        where.byte_offset = static_cast<std::size_t>(p - begin);
        where.line = line_of_offset(text, *where.byte_offset);
        return ParseError(std::move(where),
                          "arrays and objects nest deeper than " + std::to_string(max_depth) +
                              " levels; expected at most " + std::to_string(max_depth) +
                              " (the nesting limit for JSON in requests)");
      }
    } else if (depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

std::string json_excerpt(const json& value, std::size_t max_chars) {
  std::string out;
  struct Open {
    const json* container;
    json::const_iterator next;
    bool first;
  };
  std::vector<Open> open;  // as deep as the excerpt is long at most: each level adds a bracket
  const auto put = [&](const json& v) {
    if (v.is_structured()) {
      out += v.is_array() ? '[' : '{';
      open.push_back({&v, v.cbegin(), true});
    } else if (v.is_string()) {
      append_string(out, v.get_ref<const std::string&>(), max_chars + 1);
    } else {
      out += v.dump();  // a number, true, false, null or binary: short
    }
  };
  put(value);
  while (!open.empty() && out.size() <= max_chars) {
    Open& top = open.back();
    if (top.next == top.container->cend()) {
      out += top.container->is_array() ? ']' : '}';
      open.pop_back();
      continue;
    }
    if (!top.first) out += ',';
    top.first = false;
    const auto it = top.next++;
    if (top.container->is_object()) {
      append_string(out, it.key(), max_chars + 1);
      out += ':';
    }
    put(*it);  // may grow `open`: `top` is not used after this
  }
  if (out.size() <= max_chars && open.empty()) return out;
  return std::string(utf8_prefix(out, max_chars)) + "\u2026";
}

std::string text_excerpt(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  return std::string(utf8_prefix(text, max_chars)) + "\u2026";
}

}  // namespace traverse::api
