// OGC API – Features query strings ("limit=5&bbox=…&datetime=…&crs=…&name=value") percent-decoded
// as the server decodes them, through the /items parameter parser and the bbox conversion behind
// it. Only ParamError may escape.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/http/http.hpp"
#include "server/ogc/params.hpp"

using namespace traverse::server::oapif;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto query =
      traverse::server::parse_query(std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    check_format(query);
    const ItemsParams p = parse_items_params(query, {"session_id", "floor", "motion"});
    if (p.bbox && p.bbox_crs && p.bbox_crs->wgs84) (void)bbox_to_lon_lat(*p.bbox, *p.bbox_crs);
  } catch (const ParamError&) {
  }
  return 0;
}
