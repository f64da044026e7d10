#include "base/ascii.hpp"

#include <algorithm>

namespace traverse::base {

std::string_view trim_front(std::string_view s, std::string_view blanks) {
  const auto a = s.find_first_not_of(blanks);
  return a == std::string_view::npos ? std::string_view() : s.substr(a);
}

std::string_view trim_back(std::string_view s, std::string_view blanks) {
  const auto b = s.find_last_not_of(blanks);
  return b == std::string_view::npos ? std::string_view() : s.substr(0, b + 1);
}

std::string_view trim(std::string_view s, std::string_view blanks) {
  return trim_back(trim_front(s, blanks), blanks);
}

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [](char p, char q) { return lower(p) == lower(q); });
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

}  // namespace traverse::base
