#include "api/session_format.hpp"

#include "api/getsensordata.hpp"
#include "api/native_session.hpp"
#include "api/sensorlogger.hpp"
#include "api/zip_reader.hpp"

namespace traverse::api {
namespace {

// What the first bytes of an unrecognised upload most likely are, to make the error useful.
std::string looks_like(std::string_view head) {
  if (head.starts_with("PK\x03\x04")) return " (a zip archive)";
  if (head.starts_with("\x1f\x8b")) return " (gzip-compressed data)";
  if (head.starts_with("[")) return " (a JSON array, not an object)";
  if (head.starts_with("<")) return " (XML or HTML)";
  // Sensor Logger's CSVs all open with its time column.
  if (head.starts_with("time,"))
    return " (one CSV of a Sensor Logger export: give the export's zip)";
  return "";
}

// "ACCE;", "GNSS;": a GetSensorData record type opening the line.
bool starts_with_record(std::string_view s) {
  std::size_t n = 0;
  while (n < s.size() && n < 8 && ((s[n] >= 'A' && s[n] <= 'Z') || (s[n] >= '0' && s[n] <= '9')))
    ++n;
  return n >= 3 && n < s.size() && s[n] == ';';
}

// A JSON array whose first element is an object with a "sensor" member: the Sensor Logger
// export. Only the opening of the first record is looked at (the members before "sensor" are
// few), so detection stays cheap for a large upload.
bool starts_like_sensorlogger_json(std::string_view head) {
  std::size_t p = head.find_first_not_of(" \t\r\n", 1);
  if (p == std::string_view::npos || head[p] != '{') return false;
  const std::string_view first = head.substr(p, 4096);
  const std::size_t end = first.find('}');
  return first.substr(0, end).find("\"sensor\"") != std::string_view::npos;
}

std::string_view described(std::string_view format) {
  if (format == "native") return "a traverse-session/1 JSON object";
  if (format == "getsensordata") return "a GetSensorData log";
  if (format == kSensorLoggerZipFormat) return "a Sensor Logger zip export";
  return "a Sensor Logger JSON export";
}

ParsedSession parse_as(std::string_view bytes, const std::string& chosen,
                       const InflateBudget& budget) {
  if (chosen == "native" || chosen == kNativeFormat) {
    std::string_view body = bytes;
    if (body.starts_with("\xef\xbb\xbf")) body.remove_prefix(3);
    return parse_native_session(body);
  }
  if (chosen == "getsensordata") return parse_getsensordata(bytes);
  if (chosen == kSensorLoggerZipFormat) return parse_sensorlogger_zip(bytes, budget);
  if (chosen == kSensorLoggerJsonFormat) return parse_sensorlogger_json(bytes);
  return looks_like_zip(bytes) ? parse_sensorlogger_zip(bytes, budget)
                               : parse_sensorlogger_json(bytes);
}

}  // namespace

std::string detect_format(std::string_view bytes) {
  if (looks_like_zip(bytes)) return std::string(kSensorLoggerZipFormat);
  std::string_view head = bytes;
  if (head.starts_with("\xef\xbb\xbf")) head.remove_prefix(3);  // a UTF-8 byte order mark
  const std::size_t start = head.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos)
    throw ParseError({}, bytes.empty() ? "unrecognised format: the input is empty"
                                       : "unrecognised format: the input is only white space");
  head.remove_prefix(start);
  if (head.front() == '{') return "native";
  if (head.front() == '[' && starts_like_sensorlogger_json(head))
    return std::string(kSensorLoggerJsonFormat);
  if (head.front() == '%' || starts_with_record(head)) return "getsensordata";
  throw ParseError({},
                   "unrecognised format: expected a traverse-session/1 JSON object, a "
                   "GetSensorData log or a Sensor Logger export (zip or JSON), found " +
                       quote_excerpt(head, 16) + looks_like(head));
}

ParsedSession parse_session(std::string_view bytes, std::string_view format,
                            const InflateBudget& budget) {
  if (format == "auto") return parse_as(bytes, detect_format(bytes), budget);
  const std::string chosen(format);
  if (chosen != "native" && chosen != kNativeFormat && chosen != "getsensordata" &&
      chosen != kSensorLoggerZipFormat && chosen != kSensorLoggerJsonFormat &&
      chosen != "sensorlogger")
    throw ParseError({}, "unknown format \"" + chosen +
                             "\": expected auto, native, traverse-session/1, getsensordata, "
                             "sensorlogger, sensorlogger-zip or sensorlogger-json");
  try {
    return parse_as(bytes, chosen, budget);
  } catch (const ParseError& e) {
    // A format given by hand that the bytes contradict: say what they look like.
    std::string detected;
    try {
      detected = detect_format(bytes);
    } catch (const ParseError&) {
    }
    const std::string given = chosen == kNativeFormat ? "native" : chosen;
    if (detected.empty() || detected == given ||
        (given == "sensorlogger" && detected.starts_with("sensorlogger")))
      throw;
    throw ParseError(e.where, e.detail + " (the input looks like " +
                                  std::string(described(detected)) + ", not " + given +
                                  ": leave the format to be detected)");
  }
}

}  // namespace traverse::api
