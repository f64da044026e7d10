#pragma once
// Text → number, in the two dialects the project reads. Both need the whole text to be the
// number; they differ in what else they accept, so each caller picks one by name.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace traverse::base {

// std::from_chars: decimal or exponent form, "inf" and "nan" included; no blanks, no '+', no
// hexadecimal. nullopt for anything else, or out of range.
std::optional<double> parse_double(std::string_view text);
// The same, and finite.
std::optional<double> parse_finite(std::string_view text);

// A decimal integer by std::from_chars: an optional '-', digits, nothing else; nullopt beyond
// the range of int64.
std::optional<std::int64_t> parse_int64(std::string_view text);

// std::stod (strtod in the current locale): leading whitespace, '+', hexadecimal floats, "inf"
// and "nan" accepted; over- or underflow refused. For command lines and settings files.
std::optional<double> parse_double_stod(const std::string& text);

}  // namespace traverse::base
