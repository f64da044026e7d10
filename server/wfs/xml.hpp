#pragma once
// Request bodies and FILTER parameters of the WFS read with expat into a small element tree.
// A document with a DOCTYPE or any entity declaration is refused (no XXE, no entity expansion);
// external entities are never resolved.
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace traverse::server {

struct XmlElement {
  std::string name;   // local name, prefix removed ("Filter" for "fes:Filter")
  std::string qname;  // as written ("fes:Filter")
  std::vector<std::pair<std::string, std::string>> attributes;  // local names
  std::string text;  // character data directly inside, trimmed
  std::vector<XmlElement> children;
  int line = 0;  // where it starts, for error messages

  // The attribute by local name, or nullptr.
  const std::string* attribute(std::string_view local) const;
  // The first child with that local name, or nullptr.
  const XmlElement* child(std::string_view local) const;
};

// The most elements a WFS request (a POST body or a FILTER) may hold. The tree takes 40-60 times
// the size of its text (a 60 MB body of <x/> took 2.6 GB); a real GetFeature has a few dozen
// elements, a filter drawn around a selection in QGIS a few hundred (its polygon is one
// gml:posList), so 10,000 is far beyond any client and keeps a tree under a few MB.
inline constexpr std::size_t kMaxRequestElements = 10000;

// Any well-formed XML without a DTD (the server's own documents, read back by the tests). Throws
// WfsException (OperationParsingFailed, or InvalidParameterValue with `locator` when the XML came
// in a KVP parameter) naming the line and what expat said.
XmlElement parse_xml(std::string_view xml, const std::string& locator = {});

// A WFS request as parse_xml reads it, stopped at the first element past kMaxRequestElements,
// and refusing elements outside the WFS, FES, Filter, GML and OWS namespaces. Without a
// namespace (hand-written KVP filters often declare none), or with an undeclared prefix wfs,
// fes, ogc, gml or ows, only the element names those vocabularies have are taken. Throws as
// parse_xml does, naming the limit or the element.
XmlElement parse_request_xml(std::string_view xml, const std::string& locator = {});

// "fes:steps" → "steps"; "{ns}steps" → "steps"; "a/b" → "b".
std::string_view local_part(std::string_view qualified);

}  // namespace traverse::server
