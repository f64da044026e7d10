#include "api/sensorlogger_members.hpp"

#include "api/parse_error.hpp"

namespace traverse::api::sensorlogger {

namespace od = simdjson::ondemand;

void read_member_value(const OnDemandReader& reader, od::value& value, od::json_type type,
                       Member& m, const std::string& field) {
  switch (type) {
    case od::json_type::string:
      if (auto e = value.get_string().get(m.text)) reader.fail_malformed(e, field);
      break;
    case od::json_type::number:
      m.text = number_token_text(value.raw_json_token());
      break;
    case od::json_type::null:
      m.null = true;
      break;
    default:
      m.scalar = false;
  }
}

const Member* find_member(const std::vector<Member>& members, std::string_view key) {
  for (const auto& m : members)
    if (m.key == key) return &m;
  return nullptr;
}

std::optional<ColumnError> read_columns(const StreamInfo& info, const std::vector<Member>& members,
                                        double* values) {
  const std::size_t width = info.columns.size();
  for (std::size_t k = 0; k < width; ++k) {
    const auto& column = info.columns[k];
    const Member* m = find_member(members, column.name);
    if (m == nullptr || m->null || (m->scalar && m->text.empty())) {
      if (column.required)
        return ColumnError{k, m, m ? "expected a number, found an empty value" : ""};
      values[k] = engine::kNaN;
      continue;
    }
    if (!m->scalar || !parse_number(m->text, values[k]))
      return ColumnError{k, m,
                         "expected a number, found " +
                             (m->scalar ? quote_excerpt(m->text)
                                        : std::string("a value that is neither a number nor a "
                                                      "string"))};
  }
  std::size_t bad = 0;
  if (std::string why = check_record(info.stream, {values, width}, bad); !why.empty()) {
    const Member* m = find_member(members, info.columns[bad].name);
    return ColumnError{bad, m, std::move(why) + ", found " + std::string(m->text)};
  }
  return std::nullopt;
}

}  // namespace traverse::api::sensorlogger
