// OGC API – Features query strings ("limit=5&bbox=…&datetime=…&crs=…&name=value") through the
// /items parameter parser and the bbox conversion behind it. Only ParamError may escape.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/oapif_params.hpp"

using namespace traverse::server::oapif;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view q(reinterpret_cast<const char*>(data), size);
  std::vector<std::pair<std::string, std::string>> query;
  while (!q.empty()) {
    const auto amp = q.find('&');
    const std::string_view part = q.substr(0, amp);
    const auto eq = part.find('=');
    query.emplace_back(std::string(part.substr(0, eq)),
                       eq == std::string_view::npos ? "" : std::string(part.substr(eq + 1)));
    q = amp == std::string_view::npos ? std::string_view{} : q.substr(amp + 1);
  }
  try {
    check_format(query);
    const ItemsParams p = parse_items_params(query, {"session_id", "floor", "motion"});
    if (p.bbox && p.bbox_crs && p.bbox_crs->wgs84) (void)bbox_to_lon_lat(*p.bbox, *p.bbox_crs);
  } catch (const ParamError&) {
  }
  return 0;
}
