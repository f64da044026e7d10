// A --walls-from file (trajectory GeoJSON or session summary) read back for the building grid.
#include <cstdint>
#include <string_view>

#include "api/parse_error.hpp"
#include "api/walls_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    traverse::engine::WallEvidence walls = traverse::api::walls_from_json(text);
    walls.merge(walls);
    (void)traverse::engine::learnt_grid_azimuth_deg(walls);
  } catch (const traverse::api::ParseError&) {
  }
  return 0;
}
