#pragma once
// Geometries as PostGIS takes them in a bytea parameter (ST_GeomFromWKB($n, 4326)): ISO WKB,
// little endian, exact to the bit (no decimal text in between).
#include <array>
#include <string>
#include <vector>

namespace traverse::db::pg {

std::string wkb_point(double x, double y);
std::string wkb_point_z(double x, double y, double z);
std::string wkb_line_string_z(const std::vector<std::array<double, 3>>& points);

}  // namespace traverse::db::pg
