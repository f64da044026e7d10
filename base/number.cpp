#include "base/number.hpp"

#include <charconv>
#include <cmath>
#include <exception>

namespace traverse::base {

namespace {

// The whole text as one number of type T, in from_chars' syntax; nullopt otherwise.
template <class T>
std::optional<T> whole(std::string_view text) {
  T v = 0;
  const auto* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || p != end) return std::nullopt;
  return v;
}

}  // namespace

std::optional<double> parse_double(std::string_view text) {
  return whole<double>(text);
}

std::optional<double> parse_finite(std::string_view text) {
  const auto v = parse_double(text);
  return v && std::isfinite(*v) ? v : std::nullopt;
}

std::optional<std::int64_t> parse_int64(std::string_view text) {
  return whole<std::int64_t>(text);
}

std::optional<double> parse_double_stod(const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {  // no number at all, or ERANGE
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return v;
}

}  // namespace traverse::base
