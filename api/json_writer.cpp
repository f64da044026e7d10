#include "api/json_writer.hpp"

#include <charconv>
#include <cmath>

namespace traverse::api {

void JsonWriter::append_string(std::string& out, std::string_view s) {
  out += '"';
  // Most strings (names, ids, enums) need no escape: they go in runs, not character by character
  // (a page of features writes tens of thousands of them).
  std::size_t run = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out.append(s.data() + run, i - run);
    run = i + 1;
    const char ch = s[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\u00";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  out.append(s.data() + run, s.size() - run);
  out += '"';
}

void JsonWriter::append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  out.append(buf, r.ptr);
}

void JsonWriter::open(char bracket) {
  separator();
  out_ += bracket;
  fresh_ = true;
}

void JsonWriter::close(char bracket) {
  out_ += bracket;
  fresh_ = false;
}

void JsonWriter::key(std::string_view k) {
  separator();
  append_string(out_, k);
  out_ += ':';
  fresh_ = true;
}

void JsonWriter::value(double v) {
  separator();
  if (std::isfinite(v))
    append_number(out_, v);
  else
    out_ += "null";
}

void JsonWriter::value(std::string_view s) {
  separator();
  append_string(out_, s);
}

void JsonWriter::value(bool b) {
  separator();
  out_ += b ? "true" : "false";
}

void JsonWriter::raw_value(std::string_view json) {
  separator();
  out_ += json;
}

}  // namespace traverse::api
