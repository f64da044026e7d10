// HTTP Push: messages parsed with simdjson On-Demand (they are small and many), then ordered by
// messageId in a PushAssembler.
#include "api/sensorlogger_push.hpp"

#include <simdjson.h>

#include <algorithm>
#include <cmath>

#include "api/on_demand.hpp"
#include "api/parse_error.hpp"
#include "api/sensorlogger_members.hpp"
#include "api/sensorlogger_records.hpp"
#include "base/ascii.hpp"

namespace traverse::api {
namespace {

namespace od = simdjson::ondemand;
using sensorlogger::Member;
using sensorlogger::Stream;
using sensorlogger::StreamInfo;

class MessageReader : OnDemandReader {
 public:
  using OnDemandReader::OnDemandReader;

  PushMessage read() {
    od::object top;
    if (auto e = doc_.get_object().get(top)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(base_, {},
             "expected a Sensor Logger push message (a JSON object), found " +
                 quote_excerpt(original_, 16));
      fail_malformed(e, {});
    }
    PushMessage msg;
    bool have_id = false, have_payload = false;
    for (auto field_result : top) {
      od::field field;
      if (auto e = std::move(field_result).get(field)) fail_malformed(e, {});
      std::string_view key;
      if (auto e = field.unescaped_key().get(key)) fail_malformed(e, {});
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
  std::vector<Member> members_;

  std::string found(od::value& v) const {
    const std::string_view token = base::trim_back(v.raw_json_token(), base::kCSpace);
    return quote_excerpt(token, 24);
  }

  std::int64_t integer(od::value& v, const std::string& path) {
    const char* at = v.raw_json_token().data();
    std::int64_t i = 0;
    od::json_type type;
    if (auto e = v.type().get(type)) fail_malformed(e, path);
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
      if (auto e = std::move(field_result).get(field)) fail_malformed(e, path);
      Member m;
      if (auto e = field.unescaped_key().get(m.key)) fail_malformed(e, path);
      od::value value = field.value();
      od::json_type type;
      if (auto e = value.type().get(type)) fail_malformed(e, path + "." + std::string(m.key));
      m.at = value.raw_json_token().data();
      if (type == od::json_type::object && m.key == "values" && !nested) {
        od::object inner;
        if (auto e = value.get_object().get(inner)) fail_malformed(e, path + ".values");
        collect(inner, path + ".values", true);
        continue;
      }
      sensorlogger::read_member_value(*this, value, type, m, path);
      m.nested = nested;
      members_.push_back(m);
    }
  }

  const Member* find(std::string_view key) const {
    return sensorlogger::find_member(members_, key);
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
      fail_malformed(e, "payload");
    }
    std::size_t index = 0;
    for (auto item : readings) {
      const std::string path = "payload[" + std::to_string(index++) + "]";
      od::value r;
      if (auto e = std::move(item).get(r)) fail_malformed(e, path);
      read_reading(r, path, msg);
    }
  }

  // One reading: a sample of a stream the engine uses, or a count of the others.
  void read_reading(od::value& r, const std::string& path, PushMessage& msg) {
    od::object object;
    const char* at = r.raw_json_token().data();
    if (auto e = r.get_object().get(object)) {
      if (e == simdjson::INCORRECT_TYPE)
        fail(at, path,
             "expected a reading {\"name\": …, \"time\": …, \"values\": {…}}, found " + found(r));
      fail_malformed(e, path);
    }
    members_.clear();
    collect(object, path, false);
    const Member* name = find("name");
    if (name == nullptr || name->nested) fail(at, path + ".name", "expected a string, found none");
    if (!name->scalar || name->null)
      fail(name->at, path + ".name", "expected a string naming the sensor");
    const StreamInfo* info = sensorlogger::stream_for_push(name->text);
    if (info == nullptr) {
      ++msg.unused[std::string(name->text)];
      return;
    }
    PushSample sample;
    sample.name = std::string(info->push);
    const Member* time = find("time");
    if (time == nullptr) fail(at, path + ".time", "expected an integer (UTC epoch ns), found none");
    if (!time->scalar || !sensorlogger::parse_time_ns(time->text, sample.time_ns))
      fail(time->at, member_path(path, *time),
           "expected an integer (UTC epoch ns), found " +
               (time->scalar ? quote_excerpt(time->text)
                             : std::string("a value that is neither a number nor a string")));
    double values[8];
    if (const auto bad = sensorlogger::read_columns(*info, members_, values)) {
      const Member* m = bad->member;
      fail(m ? m->at : at,
           m ? member_path(path, *m)
             : path + ".values." + std::string(info->columns[bad->column].name),
           m ? bad->detail : "expected a number, found none");
    }
    store(info->stream, values, sample);
    msg.payload.push_back(std::move(sample));
  }

  static void store(Stream stream, const double* values, PushSample& sample) {
    switch (stream) {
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
  }
};

}  // namespace

PushMessage parse_sensorlogger_push(std::string_view body) {
  if (body.starts_with("\xef\xbb\xbf")) body.remove_prefix(3);
  return read_on_demand<MessageReader>(body, "message object");
}

}  // namespace traverse::api
