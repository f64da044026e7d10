#include "server/jobs/building_walls.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "api/parse_error.hpp"
#include "api/walls_json.hpp"
#include "engine/angle.hpp"

namespace traverse::server {

namespace {
constexpr double kMetresPerDegree = 111'320.0;  // of latitude; of longitude times cos φ
}  // namespace

engine::WallEvidence walls_near(const db::Catalogue& catalogue, double lat, double lon,
                                const std::string& session_id, double radius_m) {
  db::SessionQuery q;
  q.status = db::SessionStatus::done;
  const double dlat = radius_m / kMetresPerDegree;
  const double dlon = radius_m / (kMetresPerDegree * std::max(0.01, std::cos(lat * engine::kDeg)));
  q.bbox = std::array<double, 4>{lon - dlon, lat - dlat, lon + dlon, lat + dlat};
  q.limit = 500;
  engine::WallEvidence pooled;
  for (;;) {
    const db::SessionPage page = catalogue.sessions(q);
    for (const auto& rec : page.sessions) {
      if (rec.id == session_id) continue;
      try {
        pooled.merge(api::walls_from_json(rec.summary_json));
      } catch (const api::ParseError&) {
        // finished with a grid given, or before walls were kept: nothing to add
      }
    }
    if (page.next.empty()) break;
    q.after = page.next;
  }
  return pooled;
}

}  // namespace traverse::server
