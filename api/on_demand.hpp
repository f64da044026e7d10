#pragma once
// What the three simdjson On-Demand readers share (native sessions, Sensor Logger's JSON export
// and its push messages): the start of a read, and failures placed by line and byte of the text
// as given, not of simdjson's padded copy of it.
#include <simdjson.h>

#include <string>
#include <string_view>

namespace traverse::api {

// Starts simdjson On-Demand over `padded` (a copy of `bytes`) into `doc`. Throws the ParseError
// of stage1_error when its first pass refuses the text, then that of json_too_deep: On-Demand
// does not bound nesting, and once the first pass has checked the strings the depth scan sees
// the structure right. `top` names the document's top level ("object", "array", …).
void start_on_demand(std::string_view bytes, const simdjson::padded_string& padded,
                     simdjson::ondemand::parser& parser, simdjson::ondemand::document& doc,
                     std::string_view top);

// The base of a reader: the text, where its padded copy begins, and the document over that copy.
class OnDemandReader {
 public:
  OnDemandReader(std::string_view original, const simdjson::padded_string& padded,
                 simdjson::ondemand::document& doc, std::string_view top)
      : original_(original), base_(padded.data()), doc_(doc), top_(top) {}

  // A ParseError at `at` (a pointer into the padded copy; nullptr: no place) naming `field`.
  [[noreturn]] void fail(const char* at, std::string field, std::string detail) const;
  // A structural error: the document iterator knows where it stopped.
  [[noreturn]] void fail_malformed(simdjson::error_code e, std::string field) const;

 protected:
  std::string_view original_;
  const char* base_;
  simdjson::ondemand::document& doc_;

 private:
  std::string_view top_;
};

// A whole read: `Reader` (an OnDemandReader) over a document started on `bytes`, its read()'s
// result.
template <class Reader>
auto read_on_demand(std::string_view bytes, std::string_view top) {
  const simdjson::padded_string padded(bytes);
  simdjson::ondemand::parser parser;
  simdjson::ondemand::document doc;
  start_on_demand(bytes, padded, parser, doc, top);
  return Reader(bytes, padded, doc, top).read();
}

}  // namespace traverse::api
