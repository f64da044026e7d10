#include "api/on_demand.hpp"

#include "api/json_errors.hpp"
#include "api/json_limits.hpp"

namespace traverse::api {

void start_on_demand(std::string_view bytes, const simdjson::padded_string& padded,
                     simdjson::ondemand::parser& parser, simdjson::ondemand::document& doc,
                     std::string_view top) {
  if (auto e = parser.iterate(padded).get(doc)) throw stage1_error(bytes, e, top);
  if (auto deep = json_too_deep(bytes)) throw std::move(*deep);
}

void OnDemandReader::fail(const char* at, std::string field, std::string detail) const {
  throw ParseError(location_in(original_, base_, at, std::move(field)), std::move(detail));
}

void OnDemandReader::fail_malformed(simdjson::error_code e, std::string field) const {
  const char* at = nullptr;
  if (e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT)
    at = base_ + original_.size();  // the input ends too early
  else if (doc_.current_location().get(at) != simdjson::SUCCESS)
    at = nullptr;
  fail(at, std::move(field), json_error_text(e, top_));
}

}  // namespace traverse::api
