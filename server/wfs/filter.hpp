#pragma once
// FES 2.0 (WFS 2.0) and OGC Filter 1.1 / 1.0 (WFS 1.x) filters, BBOX, RESOURCEID and SORTBY to
// the store's query model (db::Filter, db::SortKey): property names are checked against the
// feature type's schema, literals typed by their column, boxes reprojected to EPSG:4326. No SQL
// is made here; the backend binds every value.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "db/feature_query.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/exception.hpp"
#include "server/wfs/xml.hpp"

namespace traverse::server {

struct FilterContext {
  WfsVersion version = WfsVersion::v2_0_0;
  const db::FeatureSchema* schema = nullptr;
  CrsName default_crs;             // for a BBOX or envelope without srsName
  std::vector<int> offered{4326};  // EPSG codes accepted in srsName
  std::string locator = "filter";  // the parameter errors name
};

// What one filter may hold, so that its cost is known before it runs. An <fes:Or> of BBOX terms
// cost 0.12 s per term over 66k steps (each is an R-tree search and an envelope test per row):
// 900 of them took 110 s. A filter QGIS or OWSLib makes has a handful of terms (the view's BBOX
// and the user's expression), so
// - 16 spatial operators (BBOX, Intersects, …) bound it to about 2 s over such a table;
// - 500 terms (operators And/Or/Not, comparisons, spatial and temporal operators, ResourceIds
//   inside them) keep the SQL within SQLite's expression depth of 1000, which each term deepens
//   by one level (an Or of 1,000 comparisons failed there), with room for the few levels the
//   query adds;
// - 10,000 ResourceIds directly under the filter (one IN list, so no depth), a page's worth;
// - And/Or/Not 16 levels deep: each level is a pair of parentheses in the SQL, and SQLite's
//   parser stack overflowed at 32 nested Ors; clients nest two or three.
inline constexpr int kMaxFilterTerms = 500;
inline constexpr int kMaxFilterNesting = 16;
inline constexpr int kMaxSpatialTerms = 16;
inline constexpr std::size_t kMaxResourceIds = 10000;

// Supported: And, Or, Not; PropertyIsEqualTo, …NotEqualTo, …LessThan, …LessThanOrEqualTo,
// …GreaterThan, …GreaterThanOrEqualTo, …Between, …Like, …Null (and …Nil); BBOX and Intersects
// (by the envelope of the geometry); ResourceId, FeatureId, GmlObjectId; During, After, Before,
// TEquals on the time column. Throws WfsException(InvalidParameterValue or
// OperationProcessingFailed, locator) naming the element, its line and what was expected, or
// (OperationProcessingFailed) the limit above that the filter passes and what it holds.
db::Filter filter_from_xml(const XmlElement& filter, const FilterContext& c);

// KVP BBOX=a,b,c,d[,crs] (axis order of the CRS form; see wfs/crs.hpp).
db::Filter bbox_from_kvp(std::string_view text, const FilterContext& c);

// RESOURCEID=steps.1,steps.2: the ids of this table (others belong to other types). More than
// kMaxResourceIds: OperationProcessingFailed.
db::Filter resource_filter(const std::vector<std::string>& ids, db::FeatureTable t,
                           const std::string& locator);

// SORTBY=col [ASC|DESC|A|D],… (the '+' of "col+DESC" arrives as a space).
std::vector<db::SortKey> sort_keys(std::string_view text, const db::FeatureSchema& schema);

// The value of a literal for a column of the schema (integer, real, boolean as 0/1, datetime as
// the stored ISO 8601 text, text as is). Throws InvalidParameterValue.
db::FeatureValue literal_for(const db::FeatureColumn& column, std::string_view text,
                             const std::string& where, const std::string& locator);

// The error of an element of a filter: InvalidParameterValue at c.locator, naming the element,
// its line and `what` was expected.
[[noreturn]] void filter_error(const FilterContext& c, const XmlElement& e,
                               const std::string& what);

// ISO 8601 with or without an offset (UTC assumed), or a date: seconds since 1970.
double parse_time(std::string_view text, const std::string& where, const std::string& locator);

}  // namespace traverse::server
