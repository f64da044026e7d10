#pragma once
// Reading sessions rows of the PostgreSQL store: the columns, in the order read_session reads
// them (timestamps as the GeoPackage's text).
#include <optional>
#include <string>

#include "db/catalogue.hpp"
#include "db/postgres/connection.hpp"

namespace traverse::db::pg {

extern const char* const kSessionColumns;
SessionRecord read_session(const Result& r, int row);
std::optional<SessionRecord> find_session(Connection& c, const std::string& id);

}  // namespace traverse::db::pg
