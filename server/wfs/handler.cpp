// /wfs: authorises, parses (KVP or XML POST), answers the operation from the store's feature
// reader, and turns every failure into the version's exception report.
#include "server/wfs/handler.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "base/ascii.hpp"
#include "db/iso_time.hpp"
#include "server/context.hpp"
#include "server/crs_offer.hpp"
#include "server/http/auth.hpp"
#include "server/http/page_stream.hpp"
#include "server/wfs/capabilities.hpp"
#include "server/wfs/filter.hpp"
#include "server/wfs/getfeature.hpp"
#include "server/wfs/request.hpp"
#include "server/wfs/schema.hpp"

namespace traverse::server {
namespace {

constexpr db::FeatureTable kAllTables[] = {db::FeatureTable::steps, db::FeatureTable::trajectories,
                                           db::FeatureTable::gnss_fixes,
                                           db::FeatureTable::control_points};

Response xml_response(std::string body, const char* type = "text/xml; charset=UTF-8") {
  Response r;
  r.content_type = type;
  r.body = std::move(body);
  return r;
}

// The version errors are answered in, before the request is parsed.
WfsVersion guess_version(const Request& r) {
  for (const auto& [k, v] : r.query) {
    const std::string key = base::lower(k);
    if (key == "version" || key == "acceptversions") {
      if (v.rfind("1.0", 0) == 0) return WfsVersion::v1_0_0;
      if (v.rfind("1.1", 0) == 0) return WfsVersion::v1_1_0;
    }
  }
  std::string_view body = r.body;
  if (body.substr(0, 5) == "<?xml") {  // the XML declaration's version is XML's, not the WFS's
    const auto end = body.find("?>");
    body = end == std::string_view::npos ? std::string_view() : body.substr(end + 2);
  }
  if (body.find("version=\"1.1") != std::string_view::npos) return WfsVersion::v1_1_0;
  if (body.find("version=\"1.0") != std::string_view::npos) return WfsVersion::v1_0_0;
  return WfsVersion::v2_0_0;
}

std::vector<WfsTypeInfo> type_infos(const Context& c) {
  std::vector<WfsTypeInfo> out;
  for (const auto t : kAllTables) {
    WfsTypeInfo info;
    info.table = t;
    info.extent = c.store.features().extent(t);
    info.crs = offered_crs(c.options.wfs_crs, info.extent);
    out.push_back(std::move(info));
  }
  return out;
}

db::Filter all_of(std::vector<db::Filter> parts) {
  if (parts.empty()) return {};
  if (parts.size() == 1) return std::move(parts[0]);
  db::Filter f;
  f.kind = db::Filter::Kind::and_;
  f.children = std::move(parts);
  return f;
}

// One table's part of a GetFeature: the query, the output CRS.
struct Part {
  const db::FeatureSchema* schema = nullptr;
  db::FeatureQuery query;
  PropertySelection properties;  // PROPERTYNAME
  std::int64_t matched = 0;
};

struct OutputCrs {
  std::string srs_name;
  CrsName crs;
};

OutputCrs output_crs(const WfsRequest& req, const std::string& srs_name,
                     const std::vector<int>& offered) {
  OutputCrs out;
  if (srs_name.empty()) {
    const bool v10 = req.version == WfsVersion::v1_0_0;
    out.srs_name = v10 ? "EPSG:4326" : crs_urn(4326);
    out.crs = CrsName{4326, !v10};
    if (req.format == WfsFormat::gml2 && !v10) {  // GML 2 readers expect x/y
      out.srs_name = "EPSG:4326";
      out.crs.northing_first = false;
    }
    return out;
  }
  const auto parsed = parse_crs_name(srs_name);
  if (!parsed)
    throw WfsException(
        "InvalidParameterValue", "srsName",
        "srsName: '" + srs_name +
            "' is not a CRS name this server reads (EPSG:code, "
            "urn:ogc:def:crs:EPSG::code, http://www.opengis.net/def/crs/EPSG/0/code)");
  if (std::find(offered.begin(), offered.end(), parsed->epsg) == offered.end())
    throw WfsException("InvalidParameterValue", "srsName",
                       "srsName: EPSG:" + std::to_string(parsed->epsg) +
                           " is not offered for this feature type (see DefaultCRS and OtherCRS)");
  out.srs_name = srs_name;
  out.crs = *parsed;
  return out;
}

// What a GetFeature reads: one part per (query, type), the CRS the answer is written in (the
// first query's), and the types named, for the schemaLocation.
struct FeaturePlan {
  std::vector<Part> parts;
  std::optional<OutputCrs> out_crs;
  std::vector<db::FeatureTable> schema_types;
};

// The tables a query reads: those it names, else (RESOURCEID or GetFeatureById alone) the types
// of its ids.
std::vector<db::FeatureTable> query_tables(const WfsQuery& q, bool by_id) {
  std::vector<db::FeatureTable> tables = q.tables;
  if (!tables.empty()) return tables;
  for (const std::string& id : q.resource_ids) {
    const auto parsed = parse_feature_id(id);
    if (!parsed) {
      if (by_id)
        throw WfsException("NotFound", "ID", "ID: no feature '" + id + "' (ids are like steps.1)",
                           404);
      throw WfsException("InvalidParameterValue", "resourceId",
                         "resourceId: '" + id + "' is no feature id; expected e.g. steps.12");
    }
    if (std::find(tables.begin(), tables.end(), parsed->first) == tables.end())
      tables.push_back(parsed->first);
  }
  return tables;
}

// One table's part of a query: its filter (FILTER, BBOX, RESOURCEID, SESSION), order and
// properties. `offered`: the table's CRSs; `oc`: the query's output CRS.
Part query_part(const WfsRequest& req, const WfsQuery& q, db::FeatureTable t,
                const std::vector<int>& offered, const OutputCrs& oc,
                const db::QueryDeadline& deadline) {
  const bool by_id = !req.stored_query_id.empty();
  Part p;
  p.schema = &db::feature_schema(t);
  FilterContext fc;
  fc.version = req.version;
  fc.schema = p.schema;
  fc.offered = offered;
  fc.default_crs = q.srs_name.empty() ? CrsName{4326, req.version != WfsVersion::v1_0_0} : oc.crs;
  std::vector<db::Filter> filters;
  if (q.filter) filters.push_back(filter_from_xml(*q.filter, fc));
  if (!q.bbox.empty()) filters.push_back(bbox_from_kvp(q.bbox, fc));
  if (!q.resource_ids.empty())
    filters.push_back(resource_filter(q.resource_ids, t, by_id ? "ID" : "resourceId"));
  p.query.table = t;
  p.query.deadline = deadline;
  p.query.filter = all_of(std::move(filters));
  p.query.session_id = req.session_id;
  p.properties = select_properties(*p.schema, q.property_names);
  if (!q.sort_by.empty()) p.query.sort = sort_keys(q.sort_by, *p.schema);
  return p;
}

FeaturePlan plan_get_feature(Context& c, const WfsRequest& req) {
  const db::FeatureReader& reader = c.store.features();
  // One deadline for the whole request: its parts are read one after the other.
  const auto deadline = db::QueryDeadline::in(c.options.query_timeout_s);
  const bool by_id = !req.stored_query_id.empty();
  FeaturePlan plan;
  for (const WfsQuery& q : req.queries) {
    for (const auto t : query_tables(q, by_id)) {
      const std::vector<int> offered = offered_crs(c.options.wfs_crs, reader.extent(t));
      const OutputCrs oc = output_crs(req, q.srs_name, offered);
      if (!plan.out_crs) plan.out_crs = oc;
      plan.parts.push_back(query_part(req, q, t, offered, oc, deadline));
      if (std::find(plan.schema_types.begin(), plan.schema_types.end(), t) ==
          plan.schema_types.end())
        plan.schema_types.push_back(t);
    }
  }
  if (!plan.out_crs) plan.out_crs = output_crs(req, "", {4326});
  return plan;
}

// GetFeatureById (or a StoredQuery of it): the feature alone in 2.0 (bare), else in a
// collection of one.
Response feature_by_id(const db::FeatureReader& reader, const WfsRequest& req,
                       const std::vector<Part>& parts, FeatureEncoder& encoder) {
  std::optional<db::FeatureRow> row;
  if (!parts.empty()) {
    const auto id = parse_feature_id(req.feature_id);
    row = reader.feature(id->first, id->second);
    if (row && !req.session_id.empty()) {
      // SESSION narrows GetFeatureById too: the row must belong to it.
      db::FeatureQuery q = parts[0].query;
      q.count = 1;
      if (reader.count_features(q) == 0) row.reset();
    }
  }
  if (!row) throw WfsException("NotFound", "ID", "ID: no feature '" + req.feature_id + "'", 404);
  Response r;
  r.content_type = mime_type(req.format);
  if (req.version == WfsVersion::v2_0_0 && req.format != WfsFormat::gml311 &&
      req.format != WfsFormat::gml2) {
    encoder.add_bare(*parts[0].schema, *row, parts[0].properties);
    r.body = bare_feature(req.format, encoder.members());
  } else {
    encoder.add(*parts[0].schema, *row, parts[0].properties);
    CollectionInfo info;
    info.matched = info.returned = 1;
    info.timestamp = db::iso_utc(db::now_unix());
    r.body = feature_collection(req.format, info, encoder.members());
  }
  return r;
}

std::string schema_location(const std::string& service_url, const WfsRequest& req,
                            const std::vector<db::FeatureTable>& schema_types) {
  std::string types;
  for (const auto t : schema_types) types += (types.empty() ? "" : ",") + type_name(t);
  return service_url + "?SERVICE=WFS&VERSION=" + to_string(req.version) +
         "&REQUEST=DescribeFeatureType&" +
         (req.version == WfsVersion::v2_0_0 ? "TYPENAMES=" : "TYPENAME=") + types;
}

// The next and previous pages of a KVP request (an XML one has no URL to page with).
void link_pages(const std::string& service_url, const WfsRequest& req, std::int64_t count,
                CollectionInfo& page) {
  if (!req.from_kvp) return;
  if (req.start_index + page.returned < page.matched && page.returned > 0)
    page.next = wfs_page_url(service_url, req.kvp, req.start_index + count, count);
  if (req.start_index > 0)
    page.previous = wfs_page_url(service_url, req.kvp,
                                 std::max<std::int64_t>(0, req.start_index - count), count);
}

// A page of one part, written as it is read; the count in the document is the cursor's, from
// the snapshot its rows come from. `eo.mapper`, when set, is made again for the body's life.
Response streamed_page(const db::FeatureReader& reader, const WfsRequest& req, const Part& part,
                       EncodeOptions eo, std::int64_t count, CollectionInfo info,
                       const std::string& service_url) {
  struct Encoding {  // what the rows are encoded with, for as long as the body lasts
    std::optional<CrsMapper> mapper;
    std::optional<FeatureEncoder> encoder;
  };
  auto enc = std::make_shared<Encoding>();
  if (eo.mapper) enc->mapper.emplace(eo.mapper->epsg());
  eo.mapper = enc->mapper ? &*enc->mapper : nullptr;
  enc->encoder.emplace(eo);
  db::FeatureQuery q = part.query;
  q.start_index = req.start_index;
  q.count = count;
  auto cursor = reader.open_features(q);
  info.matched = cursor->matched();
  info.returned = std::clamp<std::int64_t>(info.matched - req.start_index, 0, count);
  link_pages(service_url, req, count, info);
  Response r;
  r.content_type = mime_type(req.format);
  r.stream = page_body(
      collection_head(req.format, info, info.returned == 0), std::move(cursor),
      [enc, schema = part.schema, properties = part.properties](std::string& out,
                                                                const db::FeatureRow& row) {
        // The encoder appends to the server's buffer, which keeps its capacity.
        std::string& members = enc->encoder->members();
        members.swap(out);
        enc->encoder->add(*schema, row, properties);
        members.swap(out);
      },
      [format = req.format](std::string& out) { out += collection_tail(format); });
  return r;
}

// A page across the parts, in memory: STARTINDEX counts through them in order.
void read_page(const db::FeatureReader& reader, const WfsRequest& req, std::vector<Part>& parts,
               std::int64_t count, FeatureEncoder& encoder) {
  std::int64_t before = 0, left = count;
  for (Part& p : parts) {
    const std::int64_t skip = std::clamp<std::int64_t>(req.start_index - before, 0, p.matched);
    before += p.matched;
    const std::int64_t take = std::min(p.matched - skip, left);
    if (take <= 0) continue;
    p.query.start_index = skip;
    p.query.count = take;
    if (encoder.count() == 0) encoder.members().reserve(static_cast<std::size_t>(count) * 900);
    reader.read_features(p.query, [&](const db::FeatureRow& row) {
      encoder.add(*p.schema, row, p.properties);
      return true;
    });
    left = count - encoder.count();
    if (left <= 0) break;
  }
}

Response get_feature(Context& c, const WfsRequest& req) {
  const db::FeatureReader& reader = c.store.features();
  FeaturePlan plan = plan_get_feature(c, req);
  std::vector<Part>& parts = plan.parts;
  std::optional<CrsMapper> mapper;
  if (plan.out_crs->crs.epsg != 4326) mapper.emplace(plan.out_crs->crs.epsg);
  EncodeOptions eo;
  eo.format = req.format;
  eo.srs_name = plan.out_crs->srs_name;
  eo.northing_first = plan.out_crs->crs.northing_first;
  eo.mapper = mapper ? &*mapper : nullptr;
  FeatureEncoder encoder(eo);
  if (!req.stored_query_id.empty()) return feature_by_id(reader, req, parts, encoder);

  const std::string service_url = c.base_url + "/wfs";
  const std::int64_t count = std::min(req.count.value_or(kCountDefault), kCountDefault);
  CollectionInfo info;
  info.timestamp = db::iso_utc(db::now_unix());
  for (Part& p : parts) {
    p.matched = reader.count_features(p.query);
    info.matched += p.matched;
  }
  info.schema_location = schema_location(service_url, req, plan.schema_types);
  if (!req.hits && parts.size() == 1 &&
      worth_streaming(
          *parts[0].schema,
          std::min(count, parts[0].matched - std::min(req.start_index, parts[0].matched))))
    return streamed_page(reader, req, parts[0], eo, count, info, service_url);
  if (!req.hits) {
    read_page(reader, req, parts, count, encoder);
    info.returned = encoder.count();
    link_pages(service_url, req, count, info);
  }
  Response r;
  r.content_type = mime_type(req.format);
  r.body = feature_collection(req.format, info, encoder.members());
  return r;
}

Response answer(Context& c, const WfsRequest& req) {
  const std::string service_url = c.base_url + "/wfs";
  switch (req.operation) {
    case WfsOperation::get_capabilities:
      return xml_response(capabilities_xml(req.version, service_url, type_infos(c)));
    case WfsOperation::describe_feature_type: {
      std::vector<const db::FeatureSchema*> schemas;
      for (const auto t : req.types.empty() ? std::vector<db::FeatureTable>(std::begin(kAllTables),
                                                                            std::end(kAllTables))
                                            : req.types)
        schemas.push_back(&db::feature_schema(t));
      WfsFormat f = req.format == WfsFormat::geojson ? default_format(req.version) : req.format;
      return xml_response(feature_type_xsd(f, schemas),
                          f == WfsFormat::gml32  ? "text/xml; subtype=gml/3.2"
                          : f == WfsFormat::gml2 ? "text/xml; subtype=gml/2.1.2"
                                                 : "text/xml; subtype=gml/3.1.1");
    }
    case WfsOperation::list_stored_queries:
      return xml_response(list_stored_queries_xml(
          std::vector<db::FeatureTable>(std::begin(kAllTables), std::end(kAllTables))));
    case WfsOperation::describe_stored_queries:
      return xml_response(describe_stored_queries_xml(
          req.stored_query_ids.empty() ? std::vector<std::string>{kGetFeatureById}
                                       : req.stored_query_ids));
    case WfsOperation::get_feature:
      return get_feature(c, req);
  }
  return xml_response("");
}

}  // namespace

std::string wfs_page_url(const std::string& service_url,
                         const std::vector<std::pair<std::string, std::string>>& kvp,
                         long long start_index, long long count) {
  std::string url = service_url + "?";
  bool first = true;
  auto add = [&](const std::string& k, const std::string& v) {
    if (!first) url += '&';
    first = false;
    url += url_encode(k) + "=" + url_encode(v);
  };
  bool have_count = false;
  for (const auto& [k, v] : kvp) {
    const std::string key = base::lower(k);
    if (key == "startindex") continue;
    if (key == "count" || key == "maxfeatures") {
      if (!have_count) add(k, std::to_string(count));
      have_count = true;
      continue;
    }
    add(k, v);
  }
  if (!have_count) add("COUNT", std::to_string(count));
  add("STARTINDEX", std::to_string(start_index));
  return url;
}

Response wfs_refusal(const Request& r, const Response& denied) {
  Response resp = wfs_exception_response(
      guess_version(r),
      WfsException(denied.status == 401 ? "AuthenticationFailed" : "AccessForbidden", "",
                   denied.status == 401 ? "this service needs a reader token (HTTP Basic with the "
                                          "token as password, or Authorization: Bearer TOKEN)"
                                        : "the token's role may not read features",
                   denied.status));
  resp.headers = denied.headers;  // WWW-Authenticate: QGIS then asks for credentials
  return resp;
}

Response handle_wfs(Context& c, Request& r, std::string_view rest) {
  r.route = "wfs";
  WfsVersion version = guess_version(r);
  if (!rest.empty() && rest != "/")
    return wfs_exception_response(
        version, WfsException("NotFound", "", "no such resource: /wfs" + std::string(rest), 404));
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read))
    return wfs_refusal(r, *denied);
  try {
    WfsRequest req;
    const std::string type = base::lower(r.header("content-type"));
    if (r.method == "POST" && type.find("x-www-form-urlencoded") == std::string::npos) {
      req = parse_xml_request(r.body);
    } else if (r.method == "POST") {
      // A form body's KVP, like the URL's query, never holds a credential: links are made of it.
      auto kvp = parse_query(r.body);
      std::string not_a_credential;  // only the URL's ?token= authenticates
      take_token(kvp, not_a_credential);
      req = parse_kvp_request(kvp);
    } else if (r.method == "GET" || r.method == "HEAD") {
      req = parse_kvp_request(r.query);
    } else {
      throw WfsException("OperationNotSupported", "",
                         "method " + r.method + " is not supported (GET or POST)", 405);
    }
    version = req.version;
    r.log_note = std::string("wfs ") + to_string(req.version);
    return answer(c, req);
  } catch (const WfsException& e) {
    return wfs_exception_response(version, e);
  } catch (const db::QueryError& e) {
    return wfs_exception_response(version, WfsException("InvalidParameterValue", "", e.what()));
  } catch (const db::QueryTimeout& e) {
    // The same query would run as long again at once: come back when as long has passed.
    Response busy = wfs_exception_response(
        version, WfsException("OperationProcessingFailed", "", e.what(), 503));
    busy.headers.emplace_back(
        "Retry-After", std::to_string(static_cast<int>(std::ceil(c.options.query_timeout_s))));
    return busy;
  } catch (const db::ReaderBusy& e) {
    Response busy = wfs_exception_response(
        version, WfsException("OperationProcessingFailed", "", e.what(), 503));
    busy.headers.emplace_back("Retry-After", "1");
    return busy;
  } catch (const std::invalid_argument& e) {  // e.g. PROJ cannot transform a coordinate
    return wfs_exception_response(version,
                                  WfsException("OperationProcessingFailed", "", e.what(), 400));
  } catch (const std::exception& e) {
    // SQLite's and the store's words name tables and SQL: the log has them, the client not.
    r.log_note += (r.log_note.empty() ? "" : "; ") + std::string("failed: ") + e.what();
    return wfs_exception_response(
        version,
        WfsException("NoApplicableCode", "",
                     "the request failed inside the server (the server's log says why)", 500));
  }
}

}  // namespace traverse::server
