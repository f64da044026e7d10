#pragma once
// What a parser hands to ingest: the session, plus what it chose not to use and why, so nothing
// in an upload disappears without a word.
#include <string>
#include <vector>

#include "engine/session.hpp"

namespace traverse::api {

struct ParsedSession {
  engine::Session session;
  std::vector<std::string> notes;  // e.g. "skipped 11521 AHRS, 982 WIFI records (not used …)"
};

}  // namespace traverse::api
