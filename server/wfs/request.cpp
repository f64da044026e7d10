#include "server/wfs/request.hpp"

#include <algorithm>
#include <cctype>
#include <map>

#include "base/ascii.hpp"
#include "base/number.hpp"
namespace traverse::server {
namespace {

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at <= s.size();) {
    const auto next = std::min(s.find(sep, at), s.size());
    if (std::string part(base::trim(s.substr(at, next - at), base::kXmlSpace)); !part.empty())
      out.push_back(part);
    at = next + 1;
  }
  return out;
}

// "(a,b)(c)" → {"a,b", "c"}; "a,b" → {"a,b"}.
std::vector<std::string> parenthesised(std::string_view s) {
  const std::string t(base::trim(s, base::kXmlSpace));
  if (t.empty() || t.front() != '(') return {t};
  std::vector<std::string> out;
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '(' && depth++ == 0) start = i + 1;
    if (t[i] == ')' && --depth == 0) out.push_back(t.substr(start, i - start));
  }
  return out;
}

std::optional<WfsVersion> version_of(std::string_view v) {
  const std::string t(base::trim(v, base::kXmlSpace));
  if (t.rfind("2.0", 0) == 0) return WfsVersion::v2_0_0;
  if (t.rfind("1.1", 0) == 0) return WfsVersion::v1_1_0;
  if (t.rfind("1.0", 0) == 0) return WfsVersion::v1_0_0;
  return std::nullopt;
}

std::optional<WfsOperation> operation_of(std::string_view name) {
  const std::string n = base::lower(base::trim(name, base::kXmlSpace));
  if (n == "getcapabilities") return WfsOperation::get_capabilities;
  if (n == "describefeaturetype") return WfsOperation::describe_feature_type;
  if (n == "getfeature" || n == "getfeaturebyid") return WfsOperation::get_feature;
  if (n == "liststoredqueries") return WfsOperation::list_stored_queries;
  if (n == "describestoredqueries") return WfsOperation::describe_stored_queries;
  return std::nullopt;
}

std::int64_t non_negative(std::string_view text, const std::string& locator) {
  const std::string t(base::trim(text, base::kXmlSpace));
  const auto v = base::parse_int64(t);
  if (!v || *v < 0)
    throw WfsException("InvalidParameterValue", locator,
                       locator + ": expected a non-negative integer, found '" + t + "'");
  return *v;
}

std::vector<db::FeatureTable> tables_of(std::string_view list, const std::string& locator) {
  std::vector<db::FeatureTable> out;
  for (const std::string& name : split(list, ',')) out.push_back(table_of_type_name(name, locator));
  return out;
}

// The version for GetCapabilities: the first supported of ACCEPTVERSIONS, else VERSION, else the
// highest.
WfsVersion negotiate(const std::string* accept, const std::string* version) {
  if (accept && !base::trim(*accept, base::kXmlSpace).empty()) {
    for (const std::string& v : split(*accept, ','))
      if (auto known = version_of(v)) return *known;
    throw WfsException("VersionNegotiationFailed", "AcceptVersions",
                       "AcceptVersions: none of '" + *accept +
                           "' is supported; this server speaks 2.0.0, 1.1.0 and 1.0.0");
  }
  if (version)
    if (auto known = version_of(*version)) return *known;
  return WfsVersion::v2_0_0;
}

WfsVersion operation_version(const std::string* version) {
  if (!version || base::trim(*version, base::kXmlSpace).empty()) return WfsVersion::v2_0_0;
  if (auto known = version_of(*version)) return *known;
  throw WfsException("InvalidParameterValue", "version",
                     "version: '" + *version + "' is not supported (2.0.0, 1.1.0 or 1.0.0)");
}

void check_service(const std::string* service, WfsVersion v) {
  if (!service)
    throw WfsException("MissingParameterValue", "service", "service: missing; expected WFS");
  if (base::lower(base::trim(*service, base::kXmlSpace)) != "wfs")
    throw WfsException("InvalidParameterValue", "service",
                       "service: expected WFS, found '" + *service + "'");
  (void)v;
}

void set_format(WfsRequest& r, const std::string* format) {
  r.format = default_format(r.version);
  if (!format || base::trim(*format, base::kXmlSpace).empty()) return;
  const auto f = parse_output_format(*format, r.version);
  if (!f)
    throw WfsException("InvalidParameterValue", "outputFormat",
                       "outputFormat: '" + *format +
                           "' is not offered; expected application/gml+xml; version=3.2, "
                           "text/xml; subtype=gml/3.1.1, text/xml; subtype=gml/2.1.2 or "
                           "application/json");
  r.format = *f;
}

void set_result_type(WfsRequest& r, const std::string* type) {
  if (!type) return;
  const std::string t = base::lower(base::trim(*type, base::kXmlSpace));
  if (t == "hits")
    r.hits = true;
  else if (t != "results" && !t.empty())
    throw WfsException("InvalidParameterValue", "resultType",
                       "resultType: expected results or hits, found '" + *type + "'");
}

void check_stored_query(WfsRequest& r) {
  if (r.stored_query_id.empty()) return;
  if (r.stored_query_id != kGetFeatureById)
    throw WfsException("InvalidParameterValue", "STOREDQUERY_ID",
                       "STOREDQUERY_ID: unknown stored query '" + r.stored_query_id +
                           "'; this server has " + kGetFeatureById);
  if (r.feature_id.empty())
    throw WfsException("MissingParameterValue", "ID",
                       "ID: GetFeatureById needs the feature's id, e.g. ID=steps.1");
}

}  // namespace

const char* mime_type(WfsFormat f) {
  switch (f) {
    case WfsFormat::gml32:
      return "application/gml+xml; version=3.2";
    case WfsFormat::gml311:
      return "text/xml; subtype=gml/3.1.1";
    case WfsFormat::gml2:
      return "text/xml; subtype=gml/2.1.2";
    case WfsFormat::geojson:
      return "application/json";
  }
  return "application/gml+xml; version=3.2";
}

WfsFormat default_format(WfsVersion v) {
  switch (v) {
    case WfsVersion::v1_0_0:
      return WfsFormat::gml2;
    case WfsVersion::v1_1_0:
      return WfsFormat::gml311;
    case WfsVersion::v2_0_0:
      return WfsFormat::gml32;
  }
  return WfsFormat::gml32;
}

std::optional<WfsFormat> parse_output_format(std::string_view text, WfsVersion v) {
  std::string t;
  for (const char c : base::lower(text))
    if (c != ' ' && c != '\t' && c != '"') t += c;
  const auto has = [&](std::string_view s) { return t.find(s) != std::string::npos; };
  if (has("json")) return WfsFormat::geojson;
  if (t == "gml32" || has("gml/3.2") || has("version=3.2")) return WfsFormat::gml32;
  if (t == "gml3" || t == "gml31" || has("gml/3.1") || has("version=3.1")) return WfsFormat::gml311;
  if (t == "gml2" || has("gml/2")) return WfsFormat::gml2;
  // '+' may arrive as a space (already removed): "application/gmlxml".
  if (t == "text/xml" || t == "application/xml" || t == "application/gml+xml" ||
      t == "application/gmlxml" || t == "gml" || t == "xmlschema")
    return default_format(v);
  return std::nullopt;
}

db::FeatureTable table_of_type_name(std::string_view name, const std::string& locator) {
  const std::string trimmed(base::trim(name, base::kXmlSpace));
  if (auto t = db::feature_table_from(local_part(trimmed))) return *t;
  throw WfsException("InvalidParameterValue", locator,
                     locator + ": unknown feature type '" + std::string(name) +
                         "'; expected traverse:steps, traverse:trajectories, traverse:gnss_fixes "
                         "or traverse:control_points");
}

std::string type_name(db::FeatureTable t) {
  return std::string(kWfsPrefix) + ":" + std::string(db::to_string(t));
}

std::optional<std::pair<db::FeatureTable, std::int64_t>> parse_feature_id(std::string_view id) {
  const std::string t(base::trim(id, base::kXmlSpace));
  const auto dot = t.rfind('.');
  if (dot == std::string::npos) return std::nullopt;
  const auto table = db::feature_table_from(local_part(std::string_view(t).substr(0, dot)));
  if (!table) return std::nullopt;
  const auto fid = base::parse_int64(std::string_view(t).substr(dot + 1));
  if (!fid) return std::nullopt;
  return std::pair{*table, *fid};
}

namespace {

// The types a query's property names are checked against: its typeNames, else those of its
// ids (RESOURCEID alone, GetFeatureById). Ids that are no ids are refused where ids are read.
std::vector<db::FeatureTable> types_of_query(const WfsQuery& q) {
  if (!q.tables.empty()) return q.tables;
  std::vector<db::FeatureTable> out;
  for (const std::string& id : q.resource_ids)
    if (const auto parsed = parse_feature_id(id);
        parsed && std::find(out.begin(), out.end(), parsed->first) == out.end())
      out.push_back(parsed->first);
  return out;
}

std::string properties_of(const std::vector<db::FeatureTable>& tables) {
  std::string out;
  for (const auto t : tables) {
    const db::FeatureSchema& s = db::feature_schema(t);
    out += (out.empty() ? "" : "; ") + type_name(t) + ": " + s.geometry_column;
    for (const auto& c : s.columns) out += ", " + c.name;
  }
  return out;
}

// One property name as sent ("length_m", "traverse:length_m", "traverse:steps/traverse:length_m")
// → its local name, which one of the types must have ("fid" passes: the id is always written;
// "*" passes: everything). `what` starts the message ("propertyName", "PropertyName (line 4)").
std::string checked_property_name(std::string_view sent,
                                  const std::vector<db::FeatureTable>& tables,
                                  const std::string& locator, const std::string& what) {
  const std::string name(local_part(base::trim(sent, base::kXmlSpace)));
  if (name.empty())
    throw WfsException(
        "InvalidParameterValue", locator,
        what + ": '" + std::string(base::trim(sent, base::kXmlSpace)) + "' names no property");
  if (name == "*" || name == "fid" || tables.empty()) return name;
  for (const auto t : tables) {
    const db::FeatureSchema& s = db::feature_schema(t);
    if (name == s.geometry_column) return name;
    for (const auto& c : s.columns)
      if (c.name == name) return name;
  }
  throw WfsException("InvalidParameterValue", locator,
                     what + ": '" + std::string(base::trim(sent, base::kXmlSpace)) +
                         "' is not a property of the requested type (" + properties_of(tables) +
                         ")");
}

// The query's property_names from a KVP list; "*" among them (OWSLib) or none: all.
void set_property_names(WfsQuery& q, const std::vector<std::string>& sent) {
  const std::vector<db::FeatureTable> tables = types_of_query(q);
  bool all = sent.empty();
  for (const std::string& s : sent) {
    std::string name = checked_property_name(s, tables, "propertyName", "propertyName");
    if (name == "*") all = true;
    q.property_names.push_back(std::move(name));
  }
  if (all) q.property_names.clear();
}

// KVP PROPERTYNAME: "a,b" (one list for every query) or "(a,b)(c)" (one list per typeNames
// group, or one for all); "()" asks for nothing in particular, which is everything.
std::vector<std::vector<std::string>> property_name_lists(std::string_view text,
                                                          std::size_t groups) {
  const std::string t(base::trim(text, base::kXmlSpace));
  if (t.empty() || t.front() != '(') return {split(t, ',')};
  std::vector<std::vector<std::string>> out;
  for (std::size_t i = 0; i < t.size();) {
    if (std::isspace(static_cast<unsigned char>(t[i]))) {
      ++i;
      continue;
    }
    const auto close = t.find(')', i);
    const auto open = t.find('(', i + 1);
    if (t[i] != '(' || close == std::string::npos || open < close)
      throw WfsException("InvalidParameterValue", "propertyName",
                         "propertyName: '" + t + "' at character " + std::to_string(i + 1) +
                             ": expected lists in parentheses, e.g. (length_m,motion)(distance_m)");
    out.push_back(split(std::string_view(t).substr(i + 1, close - i - 1), ','));
    i = close + 1;
  }
  if (out.size() != groups && out.size() != 1)
    throw WfsException("InvalidParameterValue", "propertyName",
                       "propertyName: " + std::to_string(out.size()) + " lists for " +
                           std::to_string(groups) + " typeNames groups");
  return out;
}

// Adds a query's types to the request's (query, type) pairs; past kMaxQueryParts the request
// is refused before any of its filters is read.
void count_parts(std::size_t& parts, const WfsQuery& q, const std::string& locator) {
  parts += std::max<std::size_t>(1, q.tables.size());
  if (parts > kMaxQueryParts)
    throw WfsException("OperationProcessingFailed", locator,
                       locator + ": more than " + std::to_string(kMaxQueryParts) +
                           " queries (one per type named) in one GetFeature; ask in several");
}

// The parameters of a KVP request: names lower-case, the first value of each.
class KvpParams {
 public:
  explicit KvpParams(const std::vector<std::pair<std::string, std::string>>& query) {
    for (const auto& [k, v] : query) p_.emplace(base::lower(k), v);
  }
  const std::string* get(const char* name) const {
    const auto it = p_.find(name);
    return it == p_.end() ? nullptr : &it->second;
  }
  const std::string* get_any(std::initializer_list<const char*> names) const {
    for (const char* n : names)
      if (const std::string* v = get(n)) return v;
    return nullptr;
  }

 private:
  std::map<std::string, std::string> p_;
};

// The ad hoc queries of a KVP GetFeature: one per TYPENAMES group "(a,b)(c)", each with its
// FILTER and PROPERTYNAME list (one for all, or one per group) and the shared BBOX,
// RESOURCEID, SORTBY and SRSNAME. `names`: TYPENAMES (or TYPENAME), read at `names_locator`.
void kvp_queries(WfsRequest& r, const KvpParams& p, const std::string* names,
                 const std::string& names_locator, const std::string& srs) {
  const std::string* ids = p.get_any({"resourceid", "featureid"});
  const std::string* property_names = p.get("propertyname");
  if (!names && !ids)
    throw WfsException("MissingParameterValue", "typeNames",
                       "typeNames: missing; expected e.g. TYPENAMES=traverse:steps (or "
                       "RESOURCEID=steps.1)");
  std::vector<std::string> groups = names ? parenthesised(*names) : std::vector<std::string>{""};
  const std::string* filter = p.get("filter");
  const std::vector<std::string> filters =
      filter ? parenthesised(*filter) : std::vector<std::string>{};
  if (filter && filters.size() != groups.size() && filters.size() != 1)
    throw WfsException("InvalidParameterValue", "filter",
                       "filter: " + std::to_string(filters.size()) + " filters for " +
                           std::to_string(groups.size()) + " typeNames groups");
  const std::vector<std::vector<std::string>> property_lists =
      property_names ? property_name_lists(*property_names, groups.size())
                     : std::vector<std::vector<std::string>>{};
  std::size_t parts = 0;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    WfsQuery q;
    q.tables = tables_of(groups[i], names_locator);
    count_parts(parts, q, names_locator);
    q.srs_name = srs;
    if (const std::string* b = p.get("bbox")) q.bbox = base::trim(*b, base::kXmlSpace);
    if (ids) q.resource_ids = split(*ids, ',');
    if (const std::string* s = p.get("sortby")) q.sort_by = *s;
    if (!property_lists.empty())
      set_property_names(q, property_lists[property_lists.size() == 1 ? 0 : i]);
    if (!filters.empty())
      q.filter = parse_request_xml(filters.size() == 1 ? filters[0] : filters[i], "filter");
    r.queries.push_back(std::move(q));
  }
}

// A KVP GetFeature: its paging, format and result type, then GetFeatureById's one query (a
// stored query) or the ad hoc ones.
void kvp_get_feature(WfsRequest& r, const KvpParams& p, const std::string& request,
                     const std::string* names, const std::string& names_locator) {
  set_format(r, p.get("outputformat"));
  set_result_type(r, p.get("resulttype"));
  if (const std::string* c = p.get_any({"count", "maxfeatures"}))
    r.count = non_negative(*c, p.get("count") ? "count" : "maxFeatures");
  if (const std::string* s = p.get("startindex")) r.start_index = non_negative(*s, "startIndex");
  if (const std::string* s = p.get("session")) r.session_id = base::trim(*s, base::kXmlSpace);
  if (const std::string* s = p.get("storedquery_id"))
    r.stored_query_id = base::trim(*s, base::kXmlSpace);
  if (const std::string* s = p.get("id")) r.feature_id = base::trim(*s, base::kXmlSpace);
  if (base::lower(base::trim(request, base::kXmlSpace)) == "getfeaturebyid" &&
      r.stored_query_id.empty())
    r.stored_query_id = kGetFeatureById;
  check_stored_query(r);
  const std::string srs = p.get("srsname")
                              ? std::string(base::trim(*p.get("srsname"), base::kXmlSpace))
                              : std::string();
  if (r.stored_query_id.empty()) return kvp_queries(r, p, names, names_locator, srs);
  const std::string* property_names = p.get("propertyname");
  WfsQuery q;
  q.resource_ids = {r.feature_id};
  q.srs_name = srs;
  if (property_names) set_property_names(q, property_name_lists(*property_names, 1).at(0));
  r.queries.push_back(std::move(q));
}

// A GetFeature's wfs:StoredQuery (GetFeatureById): its id and ID parameter, as one query.
void xml_stored_query(WfsRequest& r, const XmlElement& c, std::size_t& parts) {
  r.stored_query_id = c.attribute("id")
                          ? std::string(base::trim(*c.attribute("id"), base::kXmlSpace))
                          : std::string();
  for (const XmlElement& p : c.children)
    if (p.name == "Parameter" && p.attribute("name") && base::lower(*p.attribute("name")) == "id")
      r.feature_id = p.text;
  check_stored_query(r);
  WfsQuery q;
  q.resource_ids = {r.feature_id};
  count_parts(parts, q, "StoredQuery");
  r.queries.push_back(std::move(q));
}

// The fes:SortBy of a wfs:Query as SORTBY's text: "name ORDER,…".
std::string xml_sort_by(const XmlElement& sort) {
  std::string sort_by;
  for (const XmlElement& sp : sort.children) {
    if (sp.name != "SortProperty") continue;
    const XmlElement* n = sp.child("ValueReference");
    if (!n) n = sp.child("PropertyName");
    if (!n)
      throw WfsException(
          "InvalidParameterValue", "SortBy",
          "SortBy (line " + std::to_string(sp.line) + "): SortProperty without ValueReference");
    const XmlElement* order = sp.child("SortOrder");
    sort_by +=
        (sort_by.empty() ? "" : ",") + n->text + " " + (order ? order->text : std::string("ASC"));
  }
  return sort_by;
}

// A wfs:Query: its types, srsName, filter, properties and order.
WfsQuery xml_query(const XmlElement& c, std::size_t& parts) {
  WfsQuery q;
  const std::string* names = c.attribute("typeNames");
  if (!names) names = c.attribute("typeName");
  if (!names) names = c.attribute("typenames");  // OWSLib's 2.0 POST writes it so
  if (!names)
    throw WfsException("MissingParameterValue", "typeNames",
                       "Query (line " + std::to_string(c.line) + "): missing typeNames");
  q.tables = tables_of(*names, "typeNames");
  count_parts(parts, q, "typeNames");
  if (const std::string* s = c.attribute("srsName")) q.srs_name = base::trim(*s, base::kXmlSpace);
  if (const XmlElement* f = c.child("Filter")) q.filter = *f;
  // wfs:PropertyName (2.0, 1.1) or ogc:PropertyName (1.0), one per property.
  bool star = false;
  for (const XmlElement& pn : c.children) {
    if (pn.name != "PropertyName") continue;
    std::string name = checked_property_name(pn.text, q.tables, "PropertyName",
                                             "PropertyName (line " + std::to_string(pn.line) + ")");
    star = star || name == "*";
    q.property_names.push_back(std::move(name));
  }
  if (star) q.property_names.clear();
  if (const XmlElement* sort = c.child("SortBy")) q.sort_by = xml_sort_by(*sort);
  return q;
}

// An XML GetFeature: its paging, format and result type, and its queries and stored queries.
void xml_get_feature(WfsRequest& r, const XmlElement& root) {
  set_format(r, root.attribute("outputFormat"));
  set_result_type(r, root.attribute("resultType"));
  if (const std::string* c = root.attribute("count")) r.count = non_negative(*c, "count");
  if (const std::string* c = root.attribute("maxFeatures"))
    r.count = non_negative(*c, "maxFeatures");
  if (const std::string* s = root.attribute("startIndex"))
    r.start_index = non_negative(*s, "startIndex");
  std::size_t parts = 0;
  for (const XmlElement& c : root.children) {
    if (c.name == "StoredQuery")
      xml_stored_query(r, c, parts);
    else if (c.name == "Query")
      r.queries.push_back(xml_query(c, parts));
  }
  if (r.queries.empty())
    throw WfsException("MissingParameterValue", "Query",
                       "GetFeature: expected a Query or a StoredQuery element");
}

}  // namespace

WfsRequest parse_kvp_request(const std::vector<std::pair<std::string, std::string>>& query) {
  const KvpParams p(query);
  WfsRequest r;
  r.kvp = query;
  const std::string* request = p.get("request");
  // The version first: errors are then answered in the client's version.
  if (request && operation_of(*request) == WfsOperation::get_capabilities) {
    r.version = negotiate(p.get("acceptversions"), p.get("version"));
  } else {
    r.version = operation_version(p.get("version"));
  }
  check_service(p.get("service"), r.version);
  if (!request)
    throw WfsException("MissingParameterValue", "request",
                       "request: missing; expected GetCapabilities, DescribeFeatureType, "
                       "GetFeature, ListStoredQueries or DescribeStoredQueries");
  const auto op = operation_of(*request);
  if (!op)
    throw WfsException("OperationNotSupported", "request",
                       "request: '" + *request + "' is not supported (this WFS is read-only: " +
                           "GetCapabilities, DescribeFeatureType, GetFeature, ListStoredQueries, "
                           "DescribeStoredQueries)");
  r.operation = *op;
  const std::string* names = p.get_any({"typenames", "typename"});
  const std::string names_locator = p.get("typenames") ? "typeNames" : "typeName";
  switch (r.operation) {
    case WfsOperation::get_capabilities:
    case WfsOperation::list_stored_queries:
      break;
    case WfsOperation::describe_feature_type:
      if (names)
        for (const std::string& group : parenthesised(*names))
          for (auto t : tables_of(group, names_locator)) r.types.push_back(t);
      set_format(r, p.get("outputformat"));
      break;
    case WfsOperation::describe_stored_queries:
      if (const std::string* ids = p.get("storedquery_id")) r.stored_query_ids = split(*ids, ',');
      break;
    case WfsOperation::get_feature:
      kvp_get_feature(r, p, *request, names, names_locator);
      break;
  }
  return r;
}

WfsRequest parse_xml_request(std::string_view body) {
  const XmlElement root = parse_request_xml(body);
  WfsRequest r;
  r.from_kvp = false;
  const auto op = operation_of(root.name);
  if (!op)
    throw WfsException("OperationNotSupported", root.name,
                       "request body: <" + root.qname +
                           "> is not supported (this WFS is read-only: GetCapabilities, "
                           "DescribeFeatureType, GetFeature, ListStoredQueries, "
                           "DescribeStoredQueries)");
  r.operation = *op;
  if (r.operation == WfsOperation::get_capabilities) {
    std::string accept;
    if (const XmlElement* av = root.child("AcceptVersions"))
      for (const XmlElement& v : av->children)
        if (v.name == "Version") accept += (accept.empty() ? "" : ",") + v.text;
    r.version = negotiate(&accept, root.attribute("version"));
  } else {
    r.version = operation_version(root.attribute("version"));
  }
  check_service(root.attribute("service"), r.version);
  switch (r.operation) {
    case WfsOperation::get_capabilities:
    case WfsOperation::list_stored_queries:
      break;
    case WfsOperation::describe_feature_type:
      for (const XmlElement& c : root.children)
        if (c.name == "TypeName")
          for (auto t : tables_of(c.text, "TypeName")) r.types.push_back(t);
      set_format(r, root.attribute("outputFormat"));
      break;
    case WfsOperation::describe_stored_queries:
      for (const XmlElement& c : root.children)
        if (c.name == "StoredQueryId") r.stored_query_ids.push_back(c.text);
      break;
    case WfsOperation::get_feature:
      xml_get_feature(r, root);
      break;
  }
  return r;
}

}  // namespace traverse::server
