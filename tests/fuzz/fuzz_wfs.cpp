// WFS requests: an XML POST body when the input opens with '<' (after blanks), else a KVP query
// string "a=b&c=d" (percent-decoded as the server decodes it); then every query's filter, BBOX,
// RESOURCEID and SORTBY is turned into the store's query model for each of its types, as
// wfs/handler.cpp does. Only WfsException may escape.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "db/feature_query.hpp"
#include "server/http/http.hpp"
#include "server/wfs/exception.hpp"
#include "server/wfs/filter.hpp"
#include "server/wfs/request.hpp"

using namespace traverse;
using namespace traverse::server;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto first = text.find_first_not_of(" \t\r\n");
  try {
    const WfsRequest r = first != std::string_view::npos && text[first] == '<'
                             ? parse_xml_request(text)
                             : parse_kvp_request(parse_query(text));
    for (const auto& q : r.queries) {
      for (const auto t : q.tables) {
        FilterContext fc;
        fc.version = r.version;
        fc.schema = &db::feature_schema(t);
        if (q.filter) (void)filter_from_xml(*q.filter, fc);
        if (!q.bbox.empty()) (void)bbox_from_kvp(q.bbox, fc);
        if (!q.resource_ids.empty()) (void)resource_filter(q.resource_ids, t, "RESOURCEID");
        if (!q.sort_by.empty()) (void)sort_keys(q.sort_by, *fc.schema);
      }
    }
  } catch (const WfsException&) {
  }
  return 0;
}
