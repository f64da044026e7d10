// HTTP Push: messages parsed with simdjson On-Demand (they are small and many), then ordered by
// messageId in a PushAssembler.
#include "api/sensorlogger_push.hpp"

#include <simdjson.h>

#include <algorithm>
#include <cmath>

#include "api/json_errors.hpp"
#include "api/json_limits.hpp"
#include "api/sensorlogger_records.hpp"
#include "base/ascii.hpp"

namespace traverse::api {
namespace {

namespace od = simdjson::ondemand;
using sensorlogger::Stream;
using sensorlogger::StreamInfo;

struct Member {
  std::string_view key, text;
  const char* at = nullptr;
  bool number_or_string = true, null = false;
  bool nested = false;  // inside "values"
};

class MessageReader {
 public:
  MessageReader(std::string_view original, const simdjson::padded_string& padded, od::document& doc)
      : original_(original), base_(padded.data()), doc_(doc) {}

  PushMessage read() {
    od::object top;
    if (auto e = doc_.get_object().get(top)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(base_, {},
             "expected a Sensor Logger push message (a JSON object), found " +
                 quote_excerpt(original_, 16));
      malformed(e, {});
    }
    PushMessage msg;
    bool have_id = false, have_payload = false;
    for (auto field_result : top) {
      od::field field;
      if (auto e = std::move(field_result).get(field)) malformed(e, {});
      std::string_view key;
      if (auto e = field.unescaped_key().get(key)) malformed(e, {});
      od::value v = field.value();
      if (key == "messageId") {
        msg.message_id = integer(v, "messageId");
        have_id = true;
      } else if (key == "sessionId") {
        msg.session_id = text(v, "sessionId");
      } else if (key == "deviceId") {
        msg.device_id = text(v, "deviceId");
      } else if (key == "payload") {
        read_payload(v, msg);
        have_payload = true;
      }
    }
    const char* trailing = nullptr;
    if (doc_.current_location().get(trailing) == simdjson::SUCCESS && trailing != nullptr)
      fail(trailing, {}, "malformed JSON: content after the message object");
    if (!have_id) fail(nullptr, "messageId", "expected an integer, found none");
    if (!have_payload) fail(nullptr, "payload", "expected an array of readings, found none");
    return msg;
  }

 private:
  std::string_view original_;
  const char* base_;
  od::document& doc_;
  std::vector<Member> members_;

  [[noreturn]] void fail(const char* at, std::string field, std::string detail) const {
    throw ParseError(location_in(original_, base_, at, std::move(field)), std::move(detail));
  }

  [[noreturn]] void malformed(simdjson::error_code e, std::string field) const {
    const char* at = nullptr;
    if (e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT)
      at = base_ + original_.size();
    else if (doc_.current_location().get(at) != simdjson::SUCCESS)
      at = nullptr;
    fail(at, std::move(field), json_error_text(e, "message object"));
  }

  std::string found(od::value& v) const {
    const std::string_view token = base::trim_back(v.raw_json_token(), base::kCSpace);
    return quote_excerpt(token, 24);
  }

  std::int64_t integer(od::value& v, const std::string& path) {
    const char* at = v.raw_json_token().data();
    std::int64_t i = 0;
    od::json_type type;
    if (auto e = v.type().get(type)) malformed(e, path);
    if (type == od::json_type::number) {
      if (v.get_int64().get(i) == simdjson::SUCCESS) return i;
    } else if (type == od::json_type::string) {
      std::string_view s;
      if (v.get_string().get(s) == simdjson::SUCCESS && sensorlogger::parse_time_ns(s, i)) return i;
    }
    fail(at, path, "expected an integer, found " + found(v));
  }

  std::string text(od::value& v, const std::string& path) {
    const char* at = v.raw_json_token().data();
    std::string_view s;
    if (v.get_string().get(s) != simdjson::SUCCESS)
      fail(at, path, "expected a string, found " + found(v));
    return std::string(s);
  }

  // The members of an object as text; nested `values` are flattened into the same list.
  void collect(od::object& object, const std::string& path, bool nested) {
    for (auto field_result : object) {
      od::field field;
      if (auto e = std::move(field_result).get(field)) malformed(e, path);
      Member m;
      if (auto e = field.unescaped_key().get(m.key)) malformed(e, path);
      od::value value = field.value();
      od::json_type type;
      if (auto e = value.type().get(type)) malformed(e, path + "." + std::string(m.key));
      m.at = value.raw_json_token().data();
      if (type == od::json_type::object && m.key == "values" && !nested) {
        od::object inner;
        if (auto e = value.get_object().get(inner)) malformed(e, path + ".values");
        collect(inner, path + ".values", true);
        continue;
      }
      switch (type) {
        case od::json_type::string:
          if (auto e = value.get_string().get(m.text)) malformed(e, path);
          break;
        case od::json_type::number:
          m.text = sensorlogger::number_token_text(value.raw_json_token());
          break;
        case od::json_type::null:
          m.null = true;
          break;
        default:
          m.number_or_string = false;
      }
      m.nested = nested;
      members_.push_back(m);
    }
  }

  const Member* find(std::string_view key) const {
    for (const auto& m : members_)
      if (m.key == key) return &m;
    return nullptr;
  }

  std::string member_path(const std::string& reading, const Member& m) const {
    return reading + (m.nested ? ".values." : ".") + std::string(m.key);
  }

  void read_payload(od::value& v, PushMessage& msg) {
    od::array readings;
    if (auto e = v.get_array().get(readings)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(v.raw_json_token().data(), "payload",
             "expected an array of readings, found " + found(v));
      malformed(e, "payload");
    }
    std::size_t index = 0;
    for (auto item : readings) {
      const std::string path = "payload[" + std::to_string(index++) + "]";
      od::value r;
      if (auto e = std::move(item).get(r)) malformed(e, path);
      od::object object;
      const char* at = r.raw_json_token().data();
      if (auto e = r.get_object().get(object)) {
        if (e == simdjson::INCORRECT_TYPE)
          fail(at, path,
               "expected a reading {\"name\": …, \"time\": …, \"values\": {…}}, found " + found(r));
        malformed(e, path);
      }
      members_.clear();
      collect(object, path, false);
      const Member* name = find("name");
      if (name == nullptr || name->nested)
        fail(at, path + ".name", "expected a string, found none");
      if (!name->number_or_string || name->null)
        fail(name->at, path + ".name", "expected a string naming the sensor");
      const StreamInfo* info = sensorlogger::stream_for_push(name->text);
      if (info == nullptr) {
        ++msg.unused[std::string(name->text)];
        continue;
      }
      PushSample sample;
      sample.name = std::string(info->push);
      const Member* time = find("time");
      if (time == nullptr)
        fail(at, path + ".time", "expected an integer (UTC epoch ns), found none");
      if (!time->number_or_string || !sensorlogger::parse_time_ns(time->text, sample.time_ns))
        fail(time->at, member_path(path, *time),
             "expected an integer (UTC epoch ns), found " +
                 (time->number_or_string
                      ? quote_excerpt(time->text)
                      : std::string("a value that is neither a number nor a string")));
      double values[8];
      const std::size_t width = info->columns.size();
      for (std::size_t k = 0; k < width; ++k) {
        const auto& column = info->columns[k];
        const Member* m = find(column.name);
        if (m == nullptr || m->null || (m->number_or_string && m->text.empty())) {
          if (column.required)
            fail(m ? m->at : at,
                 m ? member_path(path, *m) : path + ".values." + std::string(column.name),
                 m ? std::string("expected a number, found an empty value")
                   : "expected a number, found none");
          values[k] = engine::kNaN;
          continue;
        }
        if (!m->number_or_string || !sensorlogger::parse_number(m->text, values[k]))
          fail(m->at, member_path(path, *m),
               "expected a number, found " +
                   (m->number_or_string
                        ? quote_excerpt(m->text)
                        : std::string("a value that is neither a number nor a string")));
      }
      std::size_t bad = 0;
      if (const std::string why = sensorlogger::check_record(info->stream, {values, width}, bad);
          !why.empty()) {
        const Member* m = find(info->columns[bad].name);
        fail(m->at, member_path(path, *m), why + ", found " + std::string(m->text));
      }
      switch (info->stream) {
        case Stream::barometer:
          sample.pressure_hpa = values[0];
          break;
        case Stream::location:
          sample.latitude = values[0], sample.longitude = values[1], sample.altitude = values[2];
          sample.horizontal_accuracy = values[3], sample.vertical_accuracy = values[4];
          sample.speed = values[5], sample.bearing = values[6];
          break;
        default:
          sample.x = values[0], sample.y = values[1], sample.z = values[2];
      }
      msg.payload.push_back(std::move(sample));
    }
  }
};

}  // namespace

PushMessage parse_sensorlogger_push(std::string_view body) {
  if (body.starts_with("\xef\xbb\xbf")) body.remove_prefix(3);
  const simdjson::padded_string padded(body);
  od::parser parser;
  od::document doc;
  if (auto e = parser.iterate(padded).get(doc)) throw stage1_error(body, e, "message object");
  // simdjson's On-Demand front end does not bound nesting; its first pass has checked the
  // strings, so the depth scan sees the structure right.
  if (auto deep = json_too_deep(body)) throw std::move(*deep);
  return MessageReader(body, padded, doc).read();
}

}  // namespace traverse::api
