#pragma once
// Internal to Sensor Logger's two JSON readers (the export's records, the push messages'
// readings): an object's members as text, since the app writes its numbers as strings too and
// the columns are read from text either way.
#include <simdjson.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/on_demand.hpp"
#include "api/sensorlogger_records.hpp"

namespace traverse::api::sensorlogger {

struct Member {
  std::string_view key;
  std::string_view text;  // a string's contents or a number's token; empty for null
  const char* at = nullptr;
  bool scalar = true;  // a number or a string; false for objects, arrays, booleans
  bool null = false;
  bool nested = false;  // inside a push reading's "values"
};

// Sets m's text (or null, or not scalar) from `value`, of `type`; a string simdjson cannot
// read fails as malformed at `field`.
void read_member_value(const OnDemandReader& reader, simdjson::ondemand::value& value,
                       simdjson::ondemand::json_type type, Member& m, const std::string& field);

const Member* find_member(const std::vector<Member>& members, std::string_view key);

// A column of a record that cannot be read: which, its member (nullptr when there is none), and
// what is wrong with it (empty when there is no member: each reader says that its own way).
struct ColumnError {
  std::size_t column = 0;
  const Member* member = nullptr;
  std::string detail;
};

// The stream's columns from a record's members into `values` (NaN where an optional column is
// absent, null or empty), then checked as a record of the stream (check_record). The first
// column that fails, or nullopt.
std::optional<ColumnError> read_columns(const StreamInfo& info, const std::vector<Member>& members,
                                        double* values);

}  // namespace traverse::api::sensorlogger
