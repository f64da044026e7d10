#pragma once
// A small streaming XML writer for the documents the server writes itself (WFS capabilities,
// schemas, GML): straight into one string, no tree. Element names are kept as string_views, so
// they must outlive their element (literals and schema names do).
#include <string>
#include <string_view>
#include <vector>

namespace traverse::server {

class XmlWriter {
 public:
  XmlWriter();  // starts with the XML declaration (UTF-8)

  XmlWriter& start(std::string_view name);  // <name … (attributes may follow)
  XmlWriter& attr(std::string_view name, std::string_view value);
  XmlWriter& text(std::string_view s);  // escaped character data
  XmlWriter& raw(std::string_view s);   // already well-formed markup or character data
  XmlWriter& end();                     // </name>, or "/>" when the element stayed empty
  // <name>text</name>
  XmlWriter& element(std::string_view name, std::string_view text);

  std::string& out() { return out_; }
  std::string take() { return std::move(out_); }
  std::size_t depth() const { return open_.size(); }

  // &, <, > (and " in attributes) as entities; control characters XML 1.0 forbids are dropped.
  static void append_escaped(std::string& out, std::string_view s, bool attribute);

 private:
  void close_start_tag() {
    if (pending_) out_ += '>';
    pending_ = false;
  }
  std::string out_;
  std::vector<std::string_view> open_;
  bool pending_ = false;  // "<name attr…" written, '>' not yet
};

}  // namespace traverse::server
