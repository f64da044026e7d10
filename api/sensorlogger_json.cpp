// The JSON export, read with simdjson On-Demand: one pass over the array, each record's members
// collected as text (the app writes numbers as strings) and mapped like a CSV row.
#include <simdjson.h>

#include <map>

#include "api/json_errors.hpp"
#include "api/json_limits.hpp"
#include "api/sensorlogger.hpp"
#include "api/sensorlogger_records.hpp"

namespace traverse::api {
namespace {

namespace od = simdjson::ondemand;
using sensorlogger::Recording;
using sensorlogger::StreamInfo;

struct Member {
  std::string_view key;
  std::string_view text;  // a string's contents or a number's token; empty for null
  const char* at = nullptr;
  bool scalar = true;  // false for objects, arrays, booleans
  bool null = false;
};

class Reader {
 public:
  Reader(std::string_view original, const simdjson::padded_string& padded, od::document& doc)
      : original_(original), base_(padded.data()), doc_(doc) {}

  ParsedSession read() {
    od::array records;
    if (auto e = doc_.get_array().get(records)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(base_ + first_byte(), {},
             "expected a JSON array of Sensor Logger records, found " +
                 quote_excerpt(original_.substr(first_byte()), 16));
      fail_malformed(e, {});
    }
    std::size_t index = 0;
    for (auto item : records) {
      od::value v;
      if (auto e = std::move(item).get(v)) fail_malformed(e, path(index));
      read_record(v, index);
      ++index;
    }
    const char* trailing = nullptr;
    if (doc_.current_location().get(trailing) == simdjson::SUCCESS && trailing != nullptr)
      fail(trailing, {}, "malformed JSON: content after the top-level array");
    for (const auto& [sensor, n] : unused_counts_)
      rec_.unused[sensor] = "(" + std::to_string(n) + " records)";
    if (index == 0) throw ParseError({}, "the JSON export is an empty array: no records");
    return sensorlogger::assemble(std::move(rec_), kSensorLoggerJsonFormat);
  }

 private:
  std::string_view original_;
  const char* base_;
  od::document& doc_;
  Recording rec_;
  std::map<std::string, std::size_t> unused_counts_;
  std::vector<Member> members_;
  std::vector<std::string_view> names_, values_;

  std::size_t first_byte() const {
    const std::size_t p = original_.find_first_not_of(" \t\r\n");
    return p == std::string_view::npos ? 0 : p;
  }

  static std::string path(std::size_t index, std::string_view member = {}) {
    std::string p = "[" + std::to_string(index) + "]";
    if (!member.empty()) p += "." + std::string(member);
    return p;
  }

  [[noreturn]] void fail(const char* at, std::string field, std::string detail) const {
    throw ParseError(location_in(original_, base_, at, std::move(field)), std::move(detail));
  }

  [[noreturn]] void fail_malformed(simdjson::error_code e, std::string field) const {
    const char* at = nullptr;
    if (e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT)
      at = base_ + original_.size();
    else if (doc_.current_location().get(at) != simdjson::SUCCESS)
      at = nullptr;
    fail(at, std::move(field), json_error_text(e, "array"));
  }

  void read_record(od::value& v, std::size_t index) {
    od::object object;
    if (auto e = v.get_object().get(object)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(v.raw_json_token().data(), path(index),
             "expected a record object {\"sensor\": …, \"time\": …}, found " +
                 quote_excerpt(v.raw_json_token(), 16));
      fail_malformed(e, path(index));
    }
    members_.clear();
    for (auto field_result : object) {
      od::field field;
      if (auto e = std::move(field_result).get(field)) fail_malformed(e, path(index));
      Member m;
      if (auto e = field.unescaped_key().get(m.key)) fail_malformed(e, path(index));
      od::value value = field.value();
      od::json_type type;
      if (auto e = value.type().get(type)) fail_malformed(e, path(index, m.key));
      m.at = value.raw_json_token().data();
      switch (type) {
        case od::json_type::string:
          if (auto e = value.get_string().get(m.text)) fail_malformed(e, path(index, m.key));
          break;
        case od::json_type::number:
          m.text = sensorlogger::number_token_text(value.raw_json_token());
          break;
        case od::json_type::null:
          m.null = true;
          break;
        default:
          m.scalar = false;
      }
      members_.push_back(m);
    }
    const Member* sensor = find("sensor");
    if (sensor == nullptr)
      fail(v.raw_json_token().data(), path(index),
           "expected a member \"sensor\" naming the sensor, found none");
    if (!sensor->scalar || sensor->null)
      fail(sensor->at, path(index, "sensor"), "expected a string naming the sensor");
    const std::string_view name = sensor->text;
    if (const StreamInfo* info = sensorlogger::stream_for_file(name)) {
      read_sample(*info, index);
    } else if (name == "Metadata" || name == "metadata") {
      names_.clear();
      values_.clear();
      for (const auto& m : members_)
        if (m.scalar) names_.push_back(m.key), values_.push_back(m.text);
      sensorlogger::apply_metadata(names_, values_, rec_);
    } else {
      ++unused_counts_[std::string(name)];
    }
  }

  const Member* find(std::string_view key) const {
    for (const auto& m : members_)
      if (m.key == key) return &m;
    return nullptr;
  }

  void read_sample(const StreamInfo& info, std::size_t index) {
    auto& out = rec_[info.stream];
    if (out.source.empty()) out.source = std::string(info.file) + " records";
    const std::string tag = " (" + std::string(info.file) + ")";
    const Member* time = find("time");
    if (time == nullptr)
      fail(members_.front().at, path(index) + tag, "expected a member \"time\" (UTC epoch ns)");
    std::int64_t t = 0;
    if (!time->scalar || !sensorlogger::parse_time_ns(time->text, t))
      fail(time->at, path(index, "time") + tag,
           "expected an integer time in nanoseconds since 1970, found " +
               (time->scalar ? quote_excerpt(time->text)
                             : std::string("a value that is neither a number nor a string")));
    double values[8];
    const std::size_t width = info.columns.size();
    for (std::size_t k = 0; k < width; ++k) {
      const auto& column = info.columns[k];
      const Member* m = find(column.name);
      if (m == nullptr || m->null || (m->scalar && m->text.empty())) {
        if (column.required)
          fail(m ? m->at : time->at, path(index, column.name) + tag,
               m ? "expected a number, found an empty value"
                 : "expected a member \"" + std::string(column.name) + "\", found none");
        values[k] = engine::kNaN;
        continue;
      }
      if (!m->scalar || !sensorlogger::parse_number(m->text, values[k]))
        fail(m->at, path(index, column.name) + tag,
             "expected a number, found " +
                 (m->scalar ? quote_excerpt(m->text)
                            : std::string("a value that is neither a number nor a string")));
    }
    std::size_t bad = 0;
    if (const std::string why = sensorlogger::check_record(info.stream, {values, width}, bad);
        !why.empty())
      fail(find(info.columns[bad].name)->at, path(index, info.columns[bad].name) + tag,
           why + ", found " + std::string(find(info.columns[bad].name)->text));
    out.time.push_back(t);
    out.values.insert(out.values.end(), values, values + width);
  }
};

}  // namespace

ParsedSession parse_sensorlogger_json(std::string_view bytes) {
  if (bytes.starts_with("\xef\xbb\xbf")) bytes.remove_prefix(3);
  const simdjson::padded_string padded(bytes);
  od::parser parser;
  od::document doc;
  if (auto e = parser.iterate(padded).get(doc)) throw stage1_error(bytes, e, "array");
  // simdjson's On-Demand front end does not bound nesting; its first pass has checked the
  // strings, so the depth scan sees the structure right.
  if (auto deep = json_too_deep(bytes)) throw std::move(*deep);
  return Reader(bytes, padded, doc).read();
}

}  // namespace traverse::api
