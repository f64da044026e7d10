#pragma once
// Reading a sessions row into a SessionRecord: the one column list every query selects.
#include <optional>
#include <string>

#include "db/catalogue.hpp"
#include "db/sqlite_connection.hpp"

namespace traverse::db {

extern const char* const kSessionColumns;  // for "SELECT <kSessionColumns> FROM sessions"
SessionRecord read_session(const sqlite::Statement& st);
std::optional<SessionRecord> find_session(sqlite::Connection& c, const std::string& id);

}  // namespace traverse::db
