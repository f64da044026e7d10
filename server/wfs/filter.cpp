#include "server/wfs/filter.hpp"

#include <algorithm>
#include <sstream>

#include "base/ascii.hpp"
#include "base/number.hpp"
#include "base/utc_time.hpp"
#include "db/iso_time.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/gml_geometry.hpp"
#include "server/wfs/request.hpp"

namespace traverse::server {
namespace {

using db::Filter;

std::string column_list(const db::FeatureSchema& s) {
  std::string out;
  for (const auto& col : s.columns) out += (out.empty() ? "" : ", ") + col.name;
  return out;
}

const db::FeatureColumn* find_column(const db::FeatureSchema& s, std::string_view name) {
  for (const auto& col : s.columns)
    if (col.name == name) return &col;
  return nullptr;
}

bool is_property(const XmlElement& e) {
  return e.name == "ValueReference" || e.name == "PropertyName";
}

const db::FeatureColumn& property_column(const FilterContext& c, const XmlElement& at,
                                         const XmlElement& property) {
  const std::string name(local_part(base::trim(property.text, base::kXmlSpace)));
  if (const db::FeatureColumn* col = find_column(*c.schema, name)) return *col;
  filter_error(c, at,
               "unknown property '" + property.text + "' of " + type_name(c.schema->table) +
                   "; expected one of " + column_list(*c.schema));
}

Filter spatial(const XmlElement& e, const FilterContext& c) {
  const XmlElement* geometry = nullptr;
  for (const XmlElement& child : e.children) {
    if (is_property(child)) {
      const std::string name(local_part(base::trim(child.text, base::kXmlSpace)));
      if (name != c.schema->geometry_column)
        filter_error(c, e,
                     "'" + child.text + "' is not the geometry property; expected " +
                         c.schema->geometry_column);
    } else if (!geometry) {
      geometry = &child;
    }
  }
  if (!geometry) filter_error(c, e, "expected a gml:Envelope (or another GML geometry)");
  const CrsName crs = gml_crs(c, *geometry);
  if (e.name == "Intersects") {  // exactly; BBOX compares with the operand's envelope
    Filter f;
    f.kind = Filter::Kind::intersects;
    f.column = c.schema->geometry_column;
    f.shape = gml_shape(c, *geometry, crs);
    return f;
  }
  // Only the numbers matter here: the order of the corners is the CRS's axis order.
  const std::array<double, 4> corners = gml_envelope(c, *geometry, 2);
  return bbox_filter(corners, crs, c.offered, c.locator, c.schema->geometry_column);
}

Filter comparison(const XmlElement& e, const FilterContext& c, Filter::Op op) {
  const XmlElement* property = nullptr;
  const XmlElement* literal = nullptr;
  bool literal_first = false;
  for (const XmlElement& child : e.children) {
    if (is_property(child) && !property)
      property = &child;
    else if (child.name == "Literal" && !literal)
      literal_first = !property, literal = &child;
    else
      filter_error(
          c, e,
          "expected a ValueReference (PropertyName) and a Literal, found <" + child.qname + ">");
  }
  if (!property || !literal)
    filter_error(c, e, "expected a ValueReference (PropertyName) and a Literal");
  if (literal_first) {
    switch (op) {
      case Filter::Op::lt:
        op = Filter::Op::gt;
        break;
      case Filter::Op::le:
        op = Filter::Op::ge;
        break;
      case Filter::Op::gt:
        op = Filter::Op::lt;
        break;
      case Filter::Op::ge:
        op = Filter::Op::le;
        break;
      default:
        break;
    }
  }
  const db::FeatureColumn& col = property_column(c, e, *property);
  Filter f;
  f.kind = Filter::Kind::compare;
  f.op = op;
  f.column = col.name;
  f.value = literal_for(col, literal->text, c.locator + " line " + std::to_string(literal->line),
                        c.locator);
  if (const std::string* mc = e.attribute("matchCase"))
    f.match_case = base::lower(base::trim(*mc, base::kXmlSpace)) != "false";
  return f;
}

Filter between(const XmlElement& e, const FilterContext& c) {
  const XmlElement* property = nullptr;
  for (const XmlElement& child : e.children)
    if (is_property(child)) property = &child;
  const XmlElement* lo = e.child("LowerBoundary");
  const XmlElement* hi = e.child("UpperBoundary");
  if (!property || !lo || !hi)
    filter_error(c, e, "expected a ValueReference (PropertyName), LowerBoundary and UpperBoundary");
  const db::FeatureColumn& col = property_column(c, e, *property);
  auto bound = [&](const XmlElement& b) {
    const XmlElement* lit = b.child("Literal");
    if (!lit) filter_error(c, b, "expected a Literal");
    return literal_for(col, lit->text, c.locator + " line " + std::to_string(lit->line), c.locator);
  };
  Filter f;
  f.kind = Filter::Kind::between;
  f.column = col.name;
  f.value = bound(*lo);
  f.value2 = bound(*hi);
  return f;
}

// The pattern in the store's convention: '*' any run, '?' one character, '\' escape.
Filter like(const XmlElement& e, const FilterContext& c) {
  const XmlElement* property = nullptr;
  const XmlElement* literal = e.child("Literal");
  for (const XmlElement& child : e.children)
    if (is_property(child)) property = &child;
  if (!property || !literal)
    filter_error(c, e, "expected a ValueReference (PropertyName) and a Literal");
  const db::FeatureColumn& col = property_column(c, e, *property);
  if (col.type != db::FeatureColumn::Type::text)
    filter_error(c, e, "PropertyIsLike needs a text property; " + col.name + " is not one");
  auto one_char = [&](const char* name, char fallback) {
    const std::string* a = e.attribute(name);
    if (!a) return fallback;
    if (a->size() != 1)
      filter_error(c, e, std::string(name) + " must be one character, found '" + *a + "'");
    return (*a)[0];
  };
  // SQLite refuses patterns past 50,000 bytes with an error of its own; the stored texts are
  // ids and labels of a few dozen characters, which no longer pattern can match anyway.
  constexpr std::size_t kMaxPattern = 1000;
  if (literal->text.size() > kMaxPattern)
    filter_error(c, *literal,
                 "the pattern has " + std::to_string(literal->text.size()) +
                     " characters; at most " + std::to_string(kMaxPattern) + " are accepted");
  const char wild = one_char("wildCard", '*');
  const char single = one_char("singleChar", '?');
  const char escape =
      e.attribute("escapeChar") ? one_char("escapeChar", '\\') : one_char("escape", '\\');
  std::string pattern;
  const std::string& text = literal->text;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char ch = text[i];
    if (ch == escape && i + 1 < text.size()) {
      ch = text[++i];
      if (ch == '*' || ch == '?' || ch == '\\') pattern += '\\';
      pattern += ch;
    } else if (ch == wild) {
      pattern += '*';
    } else if (ch == single) {
      pattern += '?';
    } else {
      if (ch == '*' || ch == '?' || ch == '\\') pattern += '\\';
      pattern += ch;
    }
  }
  Filter f;
  f.kind = Filter::Kind::like;
  f.column = col.name;
  f.value = pattern;
  if (const std::string* mc = e.attribute("matchCase"))
    f.match_case = base::lower(base::trim(*mc, base::kXmlSpace)) != "false";
  return f;
}

Filter is_null(const XmlElement& e, const FilterContext& c) {
  const XmlElement* property = nullptr;
  for (const XmlElement& child : e.children)
    if (is_property(child)) property = &child;
  if (!property) filter_error(c, e, "expected a ValueReference (PropertyName)");
  Filter f;
  f.kind = Filter::Kind::is_null;
  f.column = property_column(c, e, *property).name;
  return f;
}

// The instant or period of a temporal operator: [from, to].
std::pair<double, double> time_operand(const XmlElement& g, const FilterContext& c) {
  auto instant = [&](const XmlElement& t) -> double {
    const XmlElement* pos = t.child("timePosition");
    const std::string& text = pos ? pos->text : t.text;
    return parse_time(text, c.locator + " line " + std::to_string(t.line), c.locator);
  };
  if (g.name == "TimeInstant") {
    const double t = instant(g);
    return {t, t};
  }
  if (g.name == "TimePeriod") {
    const XmlElement* b = g.child("beginPosition");
    const XmlElement* e = g.child("endPosition");
    if (!b)
      if (const XmlElement* begin = g.child("begin"))
        if (const XmlElement* ti = begin->child("TimeInstant")) b = ti->child("timePosition");
    if (!e)
      if (const XmlElement* end = g.child("end"))
        if (const XmlElement* ti = end->child("TimeInstant")) e = ti->child("timePosition");
    if (!b || !e)
      filter_error(c, g, "expected gml:beginPosition and gml:endPosition (or gml:begin/gml:end)");
    return {instant(*b), instant(*e)};
  }
  if (g.name == "Literal") {
    for (const XmlElement& child : g.children) return time_operand(child, c);
    const double t = parse_time(g.text, c.locator, c.locator);
    return {t, t};
  }
  filter_error(c, g, "expected a gml:TimePeriod or gml:TimeInstant");
}

Filter temporal(const XmlElement& e, const FilterContext& c) {
  const XmlElement* operand = nullptr;
  for (const XmlElement& child : e.children) {
    if (is_property(child)) {
      const std::string name(local_part(base::trim(child.text, base::kXmlSpace)));
      if (name != c.schema->time_column && !find_column(*c.schema, name))
        filter_error(c, e, "unknown property '" + child.text + "'");
      if (name != c.schema->time_column)
        filter_error(c, e,
                     "temporal operators apply to the time column " + c.schema->time_column +
                         ", not " + name);
    } else if (!operand) {
      operand = &child;
    }
  }
  if (!operand) filter_error(c, e, "expected a gml:TimePeriod or gml:TimeInstant");
  const auto [from, to] = time_operand(*operand, c);
  if (from > to) filter_error(c, e, "the period ends before it begins");
  Filter f;
  f.kind = Filter::Kind::during;
  f.column = c.schema->time_column;
  if (e.name == "During" || e.name == "TEquals") {
    f.from_unix = from;
    f.to_unix = to;
  } else if (e.name == "After") {
    f.from_unix = to;
  } else {  // Before
    f.to_unix = from;
  }
  return f;
}

Filter predicate(const XmlElement& e, const FilterContext& c);

Filter logical(const XmlElement& e, const FilterContext& c, Filter::Kind kind) {
  Filter f;
  f.kind = kind;
  for (const XmlElement& child : e.children) f.children.push_back(predicate(child, c));
  if (kind == Filter::Kind::not_ && f.children.size() != 1)
    filter_error(c, e, "expected exactly one operand, found " + std::to_string(f.children.size()));
  if (f.children.empty()) filter_error(c, e, "expected operands");
  if (f.children.size() == 1 && kind != Filter::Kind::not_) return std::move(f.children[0]);
  return f;
}

bool is_id(const XmlElement& e) {
  return e.name == "ResourceId" || e.name == "FeatureId" || e.name == "GmlObjectId";
}

bool is_spatial(const XmlElement& e) {
  static constexpr std::string_view kSpatial[] = {"BBOX",     "Intersects", "Disjoint", "Equals",
                                                  "Touches",  "Crosses",    "Within",   "Contains",
                                                  "Overlaps", "DWithin",    "Beyond"};
  return std::find(std::begin(kSpatial), std::end(kSpatial), e.name) != std::end(kSpatial);
}

struct FilterSize {
  int terms = 0, spatial = 0, nesting = 0;
};

// The terms of the expression under `e`, how many are spatial and how deep its And/Or/Not
// nest; the operands of a comparison or a geometry are not terms.
void measure(const XmlElement& e, FilterSize& size, int depth = 1) {
  ++size.terms;
  if (is_spatial(e)) ++size.spatial;
  if (e.name != "And" && e.name != "Or" && e.name != "Not") return;
  size.nesting = std::max(size.nesting, depth);
  for (const XmlElement& child : e.children) measure(child, size, depth + 1);
}

[[noreturn]] void too_large(const FilterContext& c, const std::string& what) {
  throw WfsException("OperationProcessingFailed", c.locator, c.locator + ": " + what);
}

Filter ids(const std::vector<const XmlElement*>& elements, const FilterContext& c) {
  std::vector<std::string> list;
  for (const XmlElement* e : elements) {
    const std::string* id = e->attribute("rid");
    if (!id) id = e->attribute("fid");
    if (!id) id = e->attribute("id");  // gml:id of GmlObjectId, prefix removed
    if (!id) filter_error(c, *e, "expected a rid (fid, gml:id) attribute");
    list.push_back(*id);
  }
  return resource_filter(list, c.schema->table, c.locator);
}

Filter predicate(const XmlElement& e, const FilterContext& c) {
  const std::string& n = e.name;
  if (n == "And") return logical(e, c, Filter::Kind::and_);
  if (n == "Or") return logical(e, c, Filter::Kind::or_);
  if (n == "Not") return logical(e, c, Filter::Kind::not_);
  if (n == "PropertyIsEqualTo") return comparison(e, c, Filter::Op::eq);
  if (n == "PropertyIsNotEqualTo") return comparison(e, c, Filter::Op::ne);
  if (n == "PropertyIsLessThan") return comparison(e, c, Filter::Op::lt);
  if (n == "PropertyIsLessThanOrEqualTo") return comparison(e, c, Filter::Op::le);
  if (n == "PropertyIsGreaterThan") return comparison(e, c, Filter::Op::gt);
  if (n == "PropertyIsGreaterThanOrEqualTo") return comparison(e, c, Filter::Op::ge);
  if (n == "PropertyIsBetween") return between(e, c);
  if (n == "PropertyIsLike") return like(e, c);
  if (n == "PropertyIsNull" || n == "PropertyIsNil") return is_null(e, c);
  if (n == "BBOX" || n == "Intersects") return spatial(e, c);
  if (n == "During" || n == "After" || n == "Before" || n == "TEquals") return temporal(e, c);
  if (is_id(e)) return ids({&e}, c);
  throw WfsException("OperationProcessingFailed", c.locator,
                     c.locator + " line " + std::to_string(e.line) + ": <" + e.qname +
                         "> is not supported; see fes:Filter_Capabilities");
}

}  // namespace

void filter_error(const FilterContext& c, const XmlElement& e, const std::string& what) {
  throw WfsException(
      "InvalidParameterValue", c.locator,
      c.locator + " line " + std::to_string(e.line) + ": <" + e.qname + ">: " + what);
}

double parse_time(std::string_view text, const std::string& where, const std::string& locator) {
  const std::string t(base::trim(text, base::kXmlSpace));
  auto attempt = [](const std::string& s) -> std::optional<double> {
    try {
      return base::parse_iso8601_utc(s);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  if (auto v = attempt(t)) return *v;
  if (auto v = attempt(t + "Z")) return *v;           // no offset: UTC
  if (auto v = attempt(t + "T00:00:00Z")) return *v;  // a date
  throw WfsException(
      "InvalidParameterValue", locator,
      where + ": expected an ISO 8601 time (2026-11-20T09:30:00Z), found '" + t + "'");
}

db::FeatureValue literal_for(const db::FeatureColumn& column, std::string_view text,
                             const std::string& where, const std::string& locator) {
  const std::string t(base::trim(text, base::kXmlSpace));
  auto bad = [&](const char* expected) -> WfsException {
    return WfsException("InvalidParameterValue", locator,
                        where + ": " + column.name + " is " + expected + ", found '" + t + "'");
  };
  switch (column.type) {
    case db::FeatureColumn::Type::integer: {
      if (const auto v = base::parse_int64(t)) return *v;
      if (const auto d = base::parse_finite(t)) return *d;
      throw bad("an integer");
    }
    case db::FeatureColumn::Type::real: {
      if (const auto d = base::parse_finite(t)) return *d;
      throw bad("a number");
    }
    case db::FeatureColumn::Type::boolean: {
      const std::string l = base::lower(t);
      if (l == "true" || l == "1") return std::int64_t{1};
      if (l == "false" || l == "0") return std::int64_t{0};
      throw bad("a boolean (true or false)");
    }
    case db::FeatureColumn::Type::datetime:
      return db::iso_utc(parse_time(t, where, locator));
    case db::FeatureColumn::Type::text:
      return std::string(text);
  }
  return std::string(text);
}

db::Filter filter_from_xml(const XmlElement& filter, const FilterContext& c) {
  if (filter.name != "Filter")
    throw WfsException(
        "InvalidParameterValue", c.locator,
        c.locator + ": expected a <fes:Filter> (or <ogc:Filter>), found <" + filter.qname + ">");
  FilterSize size;
  std::size_t top_ids = 0;
  for (const XmlElement& child : filter.children) {
    if (is_id(child))
      ++top_ids;
    else
      measure(child, size);
  }
  if (size.spatial > kMaxSpatialTerms)
    too_large(c, "the filter has " + std::to_string(size.spatial) +
                     " spatial operators (BBOX, Intersects, …); at most " +
                     std::to_string(kMaxSpatialTerms) +
                     " are accepted in one filter (use one larger box, or several requests)");
  if (size.terms > kMaxFilterTerms)
    too_large(c, "the filter has " + std::to_string(size.terms) +
                     " terms (operators and conditions); at most " +
                     std::to_string(kMaxFilterTerms) + " are accepted in one filter");
  if (size.nesting > kMaxFilterNesting)
    too_large(c, "And, Or and Not nest " + std::to_string(size.nesting) + " deep; at most " +
                     std::to_string(kMaxFilterNesting) + " levels are accepted");
  if (top_ids > kMaxResourceIds)
    too_large(c, "the filter names " + std::to_string(top_ids) + " ResourceIds; at most " +
                     std::to_string(kMaxResourceIds) + " are accepted in one filter");
  std::vector<const XmlElement*> id_elements;
  std::vector<Filter> predicates;
  for (const XmlElement& child : filter.children) {
    if (is_id(child))
      id_elements.push_back(&child);
    else
      predicates.push_back(predicate(child, c));
  }
  if (!id_elements.empty()) predicates.push_back(ids(id_elements, c));
  if (predicates.empty())
    throw WfsException("InvalidParameterValue", c.locator, c.locator + ": the filter is empty");
  if (predicates.size() == 1) return std::move(predicates[0]);
  Filter all;
  all.kind = Filter::Kind::and_;
  all.children = std::move(predicates);
  return all;
}

db::Filter bbox_from_kvp(std::string_view text, const FilterContext& c) {
  std::vector<std::string> parts;
  for (std::size_t at = 0; at <= text.size();) {
    const auto comma = std::min(text.find(',', at), text.size());
    parts.emplace_back(base::trim(text.substr(at, comma - at), base::kXmlSpace));
    at = comma + 1;
  }
  // The CRS may itself hold no commas; everything after the fourth number is the CRS.
  if (parts.size() < 4 || parts.size() > 5)
    throw WfsException("InvalidParameterValue", "bbox",
                       "bbox: expected four numbers and an optional CRS (a,b,c,d[,crs]), found '" +
                           std::string(text) + "'");
  std::array<double, 4> n{};
  for (int i = 0; i < 4; ++i) {
    const std::string& p = parts[static_cast<std::size_t>(i)];
    const auto v = base::parse_double(p);
    if (!v)
      throw WfsException("InvalidParameterValue", "bbox",
                         "bbox: number " + std::to_string(i + 1) + " is '" + p + "'");
    n[static_cast<std::size_t>(i)] = *v;
  }
  CrsName crs = c.default_crs;
  if (parts.size() == 5) {
    const auto named = parse_crs_name(parts[4]);
    if (!named)
      throw WfsException("InvalidParameterValue", "bbox",
                         "bbox: unsupported CRS '" + parts[4] + "'");
    crs = *named;
  }
  return bbox_filter(n, crs, c.offered, "bbox", c.schema ? c.schema->geometry_column : "geom");
}

db::Filter resource_filter(const std::vector<std::string>& ids, db::FeatureTable t,
                           const std::string& locator) {
  if (ids.size() > kMaxResourceIds)
    throw WfsException("OperationProcessingFailed", locator,
                       locator + ": " + std::to_string(ids.size()) + " feature ids; at most " +
                           std::to_string(kMaxResourceIds) + " are accepted in one request");
  Filter f;
  f.kind = Filter::Kind::resource_id;
  for (const std::string& id : ids) {
    const auto parsed = parse_feature_id(id);
    if (!parsed)
      throw WfsException("InvalidParameterValue", locator,
                         locator + ": '" + id + "' is no feature id; expected e.g. steps.12");
    if (parsed->first == t) f.ids.push_back(parsed->second);
  }
  if (f.ids.empty()) f.ids.push_back(-1);  // none of this type: fids are positive, -1 matches none
  return f;
}

std::vector<db::SortKey> sort_keys(std::string_view text, const db::FeatureSchema& schema) {
  std::vector<db::SortKey> out;
  for (std::size_t at = 0; at <= text.size();) {
    const auto comma = std::min(text.find(',', at), text.size());
    const std::string item(base::trim(text.substr(at, comma - at), base::kXmlSpace));
    at = comma + 1;
    if (item.empty()) continue;
    std::istringstream in(item);
    std::string name, order, extra;
    in >> name >> order >> extra;
    db::SortKey k;
    k.column = std::string(local_part(name));
    const std::string o = base::lower(order);
    if (o == "desc" || o == "d")
      k.descending = true;
    else if (!(o.empty() || o == "asc" || o == "a") || !extra.empty())
      throw WfsException("InvalidParameterValue", "sortBy",
                         "sortBy: expected 'property [ASC|DESC]', found '" + item + "'");
    if (k.column != "fid" && !find_column(schema, k.column))
      throw WfsException(
          "InvalidParameterValue", "sortBy",
          "sortBy: unknown property '" + name + "'; expected one of " + column_list(schema));
    // A key repeated changes no order, and SQLite refuses ORDER BY lists past 2,000 terms.
    if (std::none_of(out.begin(), out.end(),
                     [&](const db::SortKey& kept) { return kept.column == k.column; }))
      out.push_back(k);
  }
  return out;
}

}  // namespace traverse::server
