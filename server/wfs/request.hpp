#pragma once
// A WFS request, from KVP (GET; parameter names case-insensitive) or an XML POST body, in one
// form: the version negotiated, the operation, the queries with their still textual parts (the
// filter, BBOX, SORTBY), which wfs_filter turns into db::FeatureQuery once the type is known.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "db/feature_query.hpp"
#include "server/wfs/exception.hpp"
#include "server/wfs/xml.hpp"

namespace traverse::server {

inline constexpr const char* kWfsNamespace = "http://traverse.example/ns";
inline constexpr const char* kWfsPrefix = "traverse";
inline constexpr const char* kGetFeatureById = "urn:ogc:def:query:OGC-WFS::GetFeatureById";
inline constexpr std::int64_t kCountDefault = 10000;  // also the largest page
// The most (query, type) pairs one GetFeature may ask for. Each is counted and read on its own,
// so they multiply its cost; clients ask for one type at a time, or for the four at once.
inline constexpr std::size_t kMaxQueryParts = 8;

enum class WfsOperation {
  get_capabilities,
  describe_feature_type,
  get_feature,
  list_stored_queries,
  describe_stored_queries,
};

enum class WfsFormat { gml32, gml311, gml2, geojson };
const char* mime_type(WfsFormat f);  // the outputFormat name advertised first for it
// outputFormat as clients write it ("application/gml+xml; version=3.2", "text/xml;
// subtype=gml/3.1.1", "GML2", "application/json", …); "text/xml" alone means the version's GML.
std::optional<WfsFormat> parse_output_format(std::string_view text, WfsVersion v);
WfsFormat default_format(WfsVersion v);

struct WfsQuery {
  std::vector<db::FeatureTable> tables;   // typeNames, prefix removed and checked
  std::optional<XmlElement> filter;       // fes:Filter / ogc:Filter
  std::string bbox;                       // KVP BBOX=a,b,c,d[,crs]
  std::vector<std::string> resource_ids;  // RESOURCEID / FEATUREID: "steps.12"
  std::string sort_by;                    // "col [ASC|DESC|A|D],…"
  std::string srs_name;                   // "" = the version's default
  // PROPERTYNAME / wfs:PropertyName: local names ("length_m", "geom"), checked against the
  // types; empty = every property (also for "*").
  std::vector<std::string> property_names;
};

struct WfsRequest {
  WfsVersion version = WfsVersion::v2_0_0;
  WfsOperation operation = WfsOperation::get_capabilities;
  WfsFormat format = WfsFormat::gml32;
  std::vector<db::FeatureTable> types;  // DescribeFeatureType (empty = all)
  std::vector<WfsQuery> queries;        // GetFeature
  std::optional<std::int64_t> count;    // COUNT / MAXFEATURES
  std::int64_t start_index = 0;
  bool hits = false;                          // RESULTTYPE=hits
  std::string session_id;                     // vendor parameter SESSION
  std::string stored_query_id;                // GetFeature with a stored query
  std::string feature_id;                     // its ID parameter
  std::vector<std::string> stored_query_ids;  // DescribeStoredQueries
  bool from_kvp = true;
  std::vector<std::pair<std::string, std::string>> kvp;  // as sent, for next/previous links
};

// Throw WfsException with the OWS code and the parameter as locator; OperationProcessingFailed
// for more than kMaxQueryParts, or an XML body or filter past parse_request_xml's limits.
WfsRequest parse_kvp_request(const std::vector<std::pair<std::string, std::string>>& query);
WfsRequest parse_xml_request(std::string_view body);

// "traverse:steps", "steps", "{ns}steps" → the table; throws InvalidParameterValue (locator).
db::FeatureTable table_of_type_name(std::string_view name, const std::string& locator);
// "traverse:steps" for the table.
std::string type_name(db::FeatureTable t);
// "steps.12" → (steps, 12); nullopt when the text is no such id.
std::optional<std::pair<db::FeatureTable, std::int64_t>> parse_feature_id(std::string_view id);

}  // namespace traverse::server
