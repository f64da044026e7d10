#pragma once
// What a reader says of an input: its ParseError's text, or "accepted" when it read it.
#include <string>

#include "api/parse_error.hpp"

namespace traverse::test {

template <class Read>
std::string parse_error_of(Read&& read) {
  try {
    read();
  } catch (const api::ParseError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace traverse::test
