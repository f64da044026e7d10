#pragma once
// GetFeature responses: GML 3.2 (wfs:FeatureCollection of wfs:member, WFS 2.0), GML 3.1.1
// (gml:featureMember, WFS 1.1), GML 2 (WFS 1.0) and GeoJSON, written straight into one string
// (no tree). gml:id is "<type>.<fid>", stable across pages.
#include <cstdint>
#include <string>
#include <vector>

#include "db/feature_query.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/request.hpp"

namespace traverse::server {

struct EncodeOptions {
  WfsFormat format = WfsFormat::gml32;
  std::string srs_name = "urn:ogc:def:crs:EPSG::4326";  // written on every geometry
  bool northing_first = true;                           // axis order of srs_name
  const CrsMapper* mapper = nullptr;                    // nullptr: EPSG:4326 as stored
};

// The properties a feature of one type is written with (PROPERTYNAME). Default: all of them.
struct PropertySelection {
  bool geometry = true;
  std::vector<bool> columns;  // one per schema column; empty = every column
  bool column(std::size_t i) const { return columns.empty() || (i < columns.size() && columns[i]); }
};
// The selection for property names as WfsQuery::property_names holds them (empty = all): the
// geometry when it is named, and the columns named plus every mandatory one.
PropertySelection select_properties(const db::FeatureSchema& schema,
                                    const std::vector<std::string>& names);

// The members of a collection, appended one by one.
class FeatureEncoder {
 public:
  explicit FeatureEncoder(EncodeOptions o);
  // One feature (a wfs:member / gml:featureMember / GeoJSON Feature) of the given type, with
  // the selected properties (the id is always written).
  void add(const db::FeatureSchema& schema, const db::FeatureRow& row,
           const PropertySelection& properties = {});
  // A feature alone (GetFeatureById in 2.0): the type's element itself, or a GeoJSON Feature.
  void add_bare(const db::FeatureSchema& schema, const db::FeatureRow& row,
                const PropertySelection& properties = {});
  std::int64_t count() const { return count_; }
  std::string& members() { return out_; }

 private:
  void gml_feature(const db::FeatureSchema& schema, const db::FeatureRow& row,
                   const PropertySelection& properties);
  void json_feature(const db::FeatureSchema& schema, const db::FeatureRow& row,
                    const PropertySelection& properties);
  void coordinates(const db::FeatureRow& row, bool three_d, bool gml2);
  EncodeOptions o_;
  std::string out_;
  std::int64_t count_ = 0;
  int decimals_ = 9;
};

struct CollectionInfo {
  std::int64_t matched = 0;
  std::int64_t returned = 0;
  std::string next, previous;   // URLs, "" when none
  std::string timestamp;        // ISO 8601 UTC
  std::string schema_location;  // the DescribeFeatureType URL for the types, "" for none
};

// The whole document around the members.
std::string feature_collection(WfsFormat f, const CollectionInfo& info, const std::string& members);
// The same document in its two halves, for a page written as it is read: what comes before the
// first member (`no_members` for resultType=hits) and what comes after the last.
std::string collection_head(WfsFormat f, const CollectionInfo& info, bool no_members);
std::string collection_tail(WfsFormat f);
// The document of GetFeatureById (2.0 GML: the feature element itself).
std::string bare_feature(WfsFormat f, const std::string& feature);

// Fixed decimals, trailing zeros removed ("7.45", "2600000.125").
void append_fixed(std::string& out, double v, int decimals);

}  // namespace traverse::server
