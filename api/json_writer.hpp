#pragma once
// A small streaming JSON writer for the documents Traverse writes itself (GeoJSON, simulator
// truth, native sessions): straight into one string, no tree. The writer puts the commas:
// a separator goes before every element of a container but its first, and never after a key.
// Numbers are the shortest text that reads back to the same double; non-finite ones are null.
#include <concepts>
#include <string>
#include <string_view>

namespace traverse::api {

class JsonWriter {
 public:
  void open(char bracket);   // '{' or '['
  void close(char bracket);  // '}' or ']'
  void key(std::string_view k);

  void value(double v);
  void value(std::string_view s);
  void value(const char* s) { value(std::string_view(s)); }
  void value(bool b);
  template <std::integral T>
  void value(T v) {
    value(static_cast<double>(v));
  }
  // A value already formatted as JSON (e.g. a coordinate with a fixed number of decimals).
  void raw_value(std::string_view json);

  template <class T>
  void field(std::string_view k, const T& v) {
    key(k);
    value(v);
  }
  template <class Range>
  void numbers(std::string_view k, const Range& values) {
    key(k);
    open('[');
    for (const double v : values) value(v);
    close(']');
  }

  // "k":{…} with the members `members()` writes.
  template <class F>
  void object(std::string_view k, F&& members) {
    key(k);
    open('{');
    members();
    close('}');
  }

  // "k":[{…}, …]: an object for each item, with the members `members(item)` writes.
  template <class Range, class F>
  void objects(std::string_view k, const Range& items, F&& members) {
    key(k);
    open('[');
    for (const auto& item : items) {
      open('{');
      members(item);
      close('}');
    }
    close(']');
  }

  std::string& out() { return out_; }
  std::string take() { return std::move(out_); }

  // The pieces, for writers that lay out their own text.
  static void append_string(std::string& out, std::string_view s);
  static void append_number(std::string& out, double v);  // finite v

 private:
  void separator() {
    if (!fresh_) out_ += ',';
    fresh_ = false;
  }
  std::string out_;
  bool fresh_ = true;
};

}  // namespace traverse::api
