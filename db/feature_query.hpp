#pragma once
// The query model for reading the stored features (steps, trajectories, gnss_fixes,
// control_points) in the feature services (WFS, OGC API – Features) and the exports: every read
// path turns its request into it, and a backend's feature reader (feature_reader.hpp) turns it
// into parameterised SQL over its spatial index. Nothing from a request is ever pasted into SQL:
// column names are checked against the table's schema, values are bound.
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace traverse::db {

enum class FeatureTable { steps, trajectories, gnss_fixes, control_points };
std::string_view to_string(FeatureTable t);  // "steps", …
std::optional<FeatureTable> feature_table_from(std::string_view name);

enum class GeometryKind { point, point_z, line_string_z };

// A column of a feature table, as the services describe it (DescribeFeatureType, queryables).
struct FeatureColumn {
  std::string name;
  enum class Type { integer, real, text, boolean, datetime } type = Type::text;
  bool nullable = true;
  std::vector<std::string> values;  // the only values a text column holds; empty: any
};
struct FeatureSchema {
  FeatureTable table = FeatureTable::steps;
  GeometryKind geometry = GeometryKind::point_z;
  std::string geometry_column = "geom";
  std::vector<FeatureColumn> columns;  // without fid and geometry, in table order
  std::string time_column;  // "time" for steps and gnss_fixes, "start_time" for trajectories, none
                            // for control_points
};
const FeatureSchema& feature_schema(FeatureTable t);

using FeatureValue = std::variant<std::monostate, std::int64_t, double, std::string>;

// A geometry a filter compares the features with (FES Intersects), in EPSG:4326 lon/lat:
// a point (one part of one position), a line (one part) or polygons (their rings, outer and
// inner, all in `parts`: a position is inside when it is inside an odd number of rings).
struct Shape {
  enum class Type { point, line, polygon } type = Type::polygon;
  std::vector<std::vector<std::array<double, 2>>> parts;
};

// A filter expression (FES 2.0 / Filter 1.1 / CQL-like), evaluated by the backend in SQL.
struct Filter {
  enum class Kind {
    all,  // no condition
    and_,
    or_,
    not_,
    compare,  // column op value
    between,  // value <= column <= value2
    like,     // column LIKE pattern (wildcards '*', single '?', escape '\')
    is_null,
    bbox,         // geometry envelope intersects [min_lon, min_lat, max_lon, max_lat]
    resource_id,  // fid in ids
    during,       // time column within [from, to] (Unix seconds; either side may be open)
    intersects,   // the geometry meets `shape` (touching counts), exactly, not by envelope
  } kind = Kind::all;
  enum class Op { eq, ne, lt, le, gt, ge } op = Op::eq;
  std::string column;
  FeatureValue value, value2;
  std::array<double, 4> bbox{};
  std::vector<std::int64_t> ids;
  std::optional<double> from_unix, to_unix;
  Shape shape;                   // intersects
  std::vector<Filter> children;  // and_, or_ (two or more), not_ (one)
  bool match_case = true;        // compare/like on text
};

struct SortKey {
  std::string column;  // a schema column, or "fid"
  bool descending = false;
};

// How long a query may take: every query has a deadline, so that no filter, however costly for
// the data, holds a reader connection and a thread for long. The default is the server's
// --query-timeout-s default: a full scan of a few hundred thousand rows with a filter of the
// sizes the services accept takes a few seconds, 20 s leaves room for a loaded machine.
inline constexpr double kDefaultQueryTimeoutS = 20;
struct QueryDeadline {
  std::chrono::steady_clock::time_point at;
  double limit_s = kDefaultQueryTimeoutS;  // what `at` was set from, for the message
  static QueryDeadline in(double seconds) {
    return {std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(seconds)),
            seconds};
  }
};

struct FeatureQuery {
  FeatureTable table = FeatureTable::steps;
  Filter filter;                 // Kind::all by default
  std::string session_id;        // "" = every session
  std::vector<SortKey> sort;     // always completed by fid ascending (deterministic paging)
  std::int64_t start_index = 0;  // rows skipped
  std::int64_t count = -1;       // rows at most, -1 = all
  // Only time inside the database counts against it (not a slow client's reading of a cursor).
  // nullopt: kDefaultQueryTimeoutS from when the query starts.
  std::optional<QueryDeadline> deadline;
};

struct FeatureRow {
  std::int64_t fid = 0;
  std::vector<FeatureValue> values;  // one per schema column, in schema order
  // Coordinates in EPSG:4326 as lon, lat, z (z = 0 for 2-D geometries); empty when NULL.
  std::vector<std::array<double, 3>> coordinates;
};

// Thrown for a query the schema does not allow (unknown column, type mismatch): the services
// answer it with 400 and the message.
struct QueryError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

}  // namespace traverse::db
