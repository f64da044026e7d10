#pragma once
// ASCII text helpers shared by every layer: trimming with an explicit set of blanks, and case
// folding that leaves every byte outside A-Z alone (UTF-8 passes through unchanged).
#include <string>
#include <string_view>

namespace traverse::base {

// The blank sets the readers use; each caller names its own, so none is widened by accident.
inline constexpr std::string_view kSpaceTab = " \t";
inline constexpr std::string_view kLineSpace = " \t\r";     // a line read without its '\n'
inline constexpr std::string_view kXmlSpace = " \t\r\n";    // XML 1.0's S production
inline constexpr std::string_view kCSpace = " \t\n\v\f\r";  // std::isspace in the "C" locale

std::string_view trim_front(std::string_view s, std::string_view blanks);
std::string_view trim_back(std::string_view s, std::string_view blanks);
std::string_view trim(std::string_view s, std::string_view blanks);

// A-Z → a-z, as std::tolower in the "C" locale.
char lower(char c);
std::string lower(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
bool istarts_with(std::string_view s, std::string_view prefix);

}  // namespace traverse::base
