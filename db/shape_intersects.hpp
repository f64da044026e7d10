#pragma once
// Whether a stored geometry meets a filter's shape (FES Intersects): exactly, in the plane of
// longitude and latitude (straight edges between positions, as GML's linear interpolation says,
// and as a client drawing on a map in EPSG:4326 means; no wrap at the antimeridian). Touching
// counts: a step on the edge of a polygon intersects it.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/feature_query.hpp"

namespace traverse::db {

// `positions`: a point (one position) or a line (two or more), lon/lat (z ignored).
bool intersects(const std::vector<std::array<double, 3>>& positions, const Shape& shape);

// The shape as an SQL text parameter and back (for the SQL function traverse_intersects).
std::string encode_shape(const Shape& shape);
std::optional<Shape> decode_shape(std::string_view text);

// [min_lon, min_lat, max_lon, max_lat] of the shape's positions; throws QueryError when it has
// none, or a part with too few positions for its type, or a coordinate that is not finite.
std::array<double, 4> shape_envelope(const Shape& shape);

}  // namespace traverse::db
