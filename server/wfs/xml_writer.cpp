#include "server/wfs/xml_writer.hpp"

#include <stdexcept>

namespace traverse::server {

XmlWriter::XmlWriter() {
  out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
}

XmlWriter& XmlWriter::start(std::string_view name) {
  close_start_tag();
  out_ += '<';
  out_ += name;
  open_.push_back(name);
  pending_ = true;
  return *this;
}

XmlWriter& XmlWriter::attr(std::string_view name, std::string_view value) {
  if (!pending_)
    throw std::logic_error("XmlWriter::attr outside a start tag: " + std::string(name));
  out_ += ' ';
  out_ += name;
  out_ += "=\"";
  append_escaped(out_, value, true);
  out_ += '"';
  return *this;
}

XmlWriter& XmlWriter::text(std::string_view s) {
  close_start_tag();
  append_escaped(out_, s, false);
  return *this;
}

XmlWriter& XmlWriter::raw(std::string_view s) {
  close_start_tag();
  out_ += s;
  return *this;
}

XmlWriter& XmlWriter::end() {
  if (open_.empty()) throw std::logic_error("XmlWriter::end without an open element");
  if (pending_) {
    out_ += "/>";
    pending_ = false;
  } else {
    out_ += "</";
    out_ += open_.back();
    out_ += '>';
  }
  open_.pop_back();
  return *this;
}

XmlWriter& XmlWriter::element(std::string_view name, std::string_view text_) {
  start(name);
  text(text_);
  return end();
}

void XmlWriter::append_escaped(std::string& out, std::string_view s, bool attribute) {
  std::size_t plain = 0;  // start of the run copied as is
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const char* entity = nullptr;
    switch (c) {
      case '&':
        entity = "&amp;";
        break;
      case '<':
        entity = "&lt;";
        break;
      case '>':
        entity = "&gt;";
        break;
      case '"':
        entity = attribute ? "&quot;" : nullptr;
        break;
      case '\t':
      case '\n':
      case '\r':
        entity = attribute ? (c == '\t' ? "&#9;" : c == '\n' ? "&#10;" : "&#13;") : nullptr;
        break;
      default:
        break;
    }
    const bool forbidden = c < 0x20 && c != '\t' && c != '\n' && c != '\r';
    if (!entity && !forbidden) continue;
    out.append(s.data() + plain, i - plain);
    if (entity) out += entity;
    plain = i + 1;
  }
  out.append(s.data() + plain, s.size() - plain);
}

}  // namespace traverse::server
