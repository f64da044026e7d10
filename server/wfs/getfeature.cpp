#include "server/wfs/getfeature.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "api/json_writer.hpp"
#include "server/wfs/xml_writer.hpp"

namespace traverse::server {
namespace {

constexpr const char* kGml32 = "http://www.opengis.net/gml/3.2";
constexpr const char* kGml = "http://www.opengis.net/gml";

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

void append_fixed(std::string& out, double v, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  const char* end = r.ptr;
  if (decimals > 0) {
    while (end > buf && end[-1] == '0') --end;
    if (end > buf && end[-1] == '.') --end;
  }
  if (end - buf == 2 && buf[0] == '-' && buf[1] == '0') {  // "-0.000" → "0"
    out += '0';
    return;
  }
  out.append(buf, static_cast<std::size_t>(end - buf));
}

PropertySelection select_properties(const db::FeatureSchema& s,
                                    const std::vector<std::string>& names) {
  PropertySelection sel;
  if (names.empty()) return sel;
  const auto named = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  sel.geometry = named(s.geometry_column);
  // The columns DescribeFeatureType declares minOccurs=1 (session_id, index, t, …) are written
  // even when not named: without them the document would not validate against our own schema,
  // and WFS 2.0 §7.9.2.4.4 lets the server add the mandatory properties to those asked for.
  sel.columns.reserve(s.columns.size());
  for (const db::FeatureColumn& c : s.columns) sel.columns.push_back(!c.nullable || named(c.name));
  return sel;
}

FeatureEncoder::FeatureEncoder(EncodeOptions o) : o_(std::move(o)) {
  decimals_ = o_.mapper && !o_.mapper->geographic() ? 3 : 9;
}

void FeatureEncoder::coordinates(const db::FeatureRow& row, bool three_d, bool gml2) {
  bool first = true;
  for (const auto& c : row.coordinates) {
    double a = c[0], b = c[1];
    if (o_.mapper) {
      const auto xy = o_.mapper->forward(c[0], c[1]);
      a = xy[0];
      b = xy[1];
    }
    if (o_.northing_first && o_.format != WfsFormat::geojson) std::swap(a, b);
    if (!first) out_ += o_.format == WfsFormat::geojson ? ',' : ' ';
    first = false;
    const char sep = gml2 || o_.format == WfsFormat::geojson ? ',' : ' ';
    if (o_.format == WfsFormat::geojson) out_ += '[';
    append_fixed(out_, a, decimals_);
    out_ += sep;
    append_fixed(out_, b, decimals_);
    if (three_d) {
      out_ += sep;
      append_fixed(out_, c[2], 3);
    }
    if (o_.format == WfsFormat::geojson) out_ += ']';
  }
}

void FeatureEncoder::gml_feature(const db::FeatureSchema& s, const db::FeatureRow& row,
                                 const PropertySelection& sel) {
  const std::string_view table = db::to_string(s.table);
  const bool v32 = o_.format == WfsFormat::gml32, gml2 = o_.format == WfsFormat::gml2;
  std::string id(table);
  id += '.';
  append_int(id, row.fid);
  out_ += "<traverse:";
  out_ += table;
  out_ += gml2 ? " fid=\"" : " gml:id=\"";
  out_ += id;
  out_ += "\">";
  if (sel.geometry && !row.coordinates.empty()) {
    const bool line = s.geometry == db::GeometryKind::line_string_z;
    const bool three_d = s.geometry != db::GeometryKind::point;
    const char* element = line ? "gml:LineString" : "gml:Point";
    out_ += "<traverse:";
    out_ += s.geometry_column;
    out_ += "><";
    out_ += element;
    if (v32) {
      out_ += " gml:id=\"";
      out_ += id;
      out_ += ".geom\"";
    }
    out_ += " srsName=\"";
    XmlWriter::append_escaped(out_, o_.srs_name, true);
    out_ += "\">";
    if (gml2) {
      out_ += "<gml:coordinates decimal=\".\" cs=\",\" ts=\" \">";
    } else {
      out_ += line ? "<gml:posList" : "<gml:pos";
      out_ += three_d ? " srsDimension=\"3\">" : " srsDimension=\"2\">";
    }
    coordinates(row, three_d, gml2);
    out_ += gml2 ? "</gml:coordinates>" : line ? "</gml:posList>" : "</gml:pos>";
    out_ += "</";
    out_ += element;
    out_ += "></traverse:";
    out_ += s.geometry_column;
    out_ += '>';
  }
  for (std::size_t i = 0; i < s.columns.size() && i < row.values.size(); ++i) {
    const db::FeatureColumn& col = s.columns[i];
    const db::FeatureValue& v = row.values[i];
    if (!sel.column(i) || std::holds_alternative<std::monostate>(v)) continue;
    if (const double* d = std::get_if<double>(&v); d && !std::isfinite(*d)) continue;
    out_ += "<traverse:";
    out_ += col.name;
    out_ += '>';
    if (col.type == db::FeatureColumn::Type::boolean) {
      const bool b = std::holds_alternative<std::int64_t>(v) ? std::get<std::int64_t>(v) != 0
                     : std::holds_alternative<double>(v)
                         ? std::get<double>(v) != 0
                         : std::get<std::string>(v) == "true" || std::get<std::string>(v) == "1";
      out_ += b ? "true" : "false";
    } else if (const auto* n = std::get_if<std::int64_t>(&v)) {
      append_int(out_, *n);
    } else if (const auto* d = std::get_if<double>(&v)) {
      if (col.type == db::FeatureColumn::Type::integer && std::trunc(*d) == *d &&
          std::abs(*d) < 9e15)
        append_int(out_, static_cast<std::int64_t>(*d));
      else
        api::JsonWriter::append_number(out_, *d);
    } else {
      XmlWriter::append_escaped(out_, std::get<std::string>(v), false);
    }
    out_ += "</traverse:";
    out_ += col.name;
    out_ += '>';
  }
  out_ += "</traverse:";
  out_ += table;
  out_ += '>';
}

void FeatureEncoder::json_feature(const db::FeatureSchema& s, const db::FeatureRow& row,
                                  const PropertySelection& sel) {
  out_ += "{\"type\":\"Feature\",\"id\":\"";
  out_ += db::to_string(s.table);
  out_ += '.';
  append_int(out_, row.fid);
  out_ += "\",\"geometry\":";
  if (!sel.geometry || row.coordinates.empty()) {
    out_ += "null";
  } else {
    const bool line = s.geometry == db::GeometryKind::line_string_z;
    out_ += line ? "{\"type\":\"LineString\",\"coordinates\":["
                 : "{\"type\":\"Point\",\"coordinates\":";
    // A point's coordinates are its one position; a line's, the list of them.
    coordinates(row, s.geometry != db::GeometryKind::point, false);
    out_ += line ? "]}" : "}";
  }
  out_ += ",\"properties\":{";
  bool first = true;
  for (std::size_t i = 0; i < s.columns.size() && i < row.values.size(); ++i) {
    const db::FeatureColumn& col = s.columns[i];
    const db::FeatureValue& v = row.values[i];
    if (!sel.column(i)) continue;
    if (!first) out_ += ',';
    first = false;
    api::JsonWriter::append_string(out_, col.name);
    out_ += ':';
    if (std::holds_alternative<std::monostate>(v)) {
      out_ += "null";
    } else if (col.type == db::FeatureColumn::Type::boolean &&
               !std::holds_alternative<std::string>(v)) {
      const bool b = std::holds_alternative<std::int64_t>(v) ? std::get<std::int64_t>(v) != 0
                                                             : std::get<double>(v) != 0;
      out_ += b ? "true" : "false";
    } else if (const auto* n = std::get_if<std::int64_t>(&v)) {
      append_int(out_, *n);
    } else if (const auto* d = std::get_if<double>(&v)) {
      if (std::isfinite(*d))
        api::JsonWriter::append_number(out_, *d);
      else
        out_ += "null";
    } else {
      api::JsonWriter::append_string(out_, std::get<std::string>(v));
    }
  }
  out_ += "}}";
}

void FeatureEncoder::add(const db::FeatureSchema& s, const db::FeatureRow& row,
                         const PropertySelection& sel) {
  switch (o_.format) {
    case WfsFormat::gml32:
      out_ += "<wfs:member>";
      gml_feature(s, row, sel);
      out_ += "</wfs:member>\n";
      break;
    case WfsFormat::gml311:
    case WfsFormat::gml2:
      out_ += "<gml:featureMember>";
      gml_feature(s, row, sel);
      out_ += "</gml:featureMember>\n";
      break;
    case WfsFormat::geojson:
      if (count_ > 0) out_ += ",\n";
      json_feature(s, row, sel);
      break;
  }
  ++count_;
}

void FeatureEncoder::add_bare(const db::FeatureSchema& s, const db::FeatureRow& row,
                              const PropertySelection& sel) {
  if (o_.format == WfsFormat::geojson)
    json_feature(s, row, sel);
  else
    gml_feature(s, row, sel);
  ++count_;
}

std::string collection_head(WfsFormat f, const CollectionInfo& info, bool no_members) {
  std::string out;
  if (f == WfsFormat::geojson) {
    out += "{\"type\":\"FeatureCollection\",\"numberMatched\":";
    append_int(out, info.matched);
    out += ",\"numberReturned\":";
    append_int(out, info.returned);
    out += ",\"timeStamp\":";
    api::JsonWriter::append_string(out, info.timestamp);
    if (!info.next.empty() || !info.previous.empty()) {
      out += ",\"links\":[";
      bool first = true;
      for (const auto& [rel, href] :
           {std::pair{"next", &info.next}, std::pair{"previous", &info.previous}}) {
        if (href->empty()) continue;
        if (!first) out += ',';
        first = false;
        out += "{\"rel\":\"";
        out += rel;
        out += "\",\"type\":\"application/json\",\"href\":";
        api::JsonWriter::append_string(out, *href);
        out += '}';
      }
      out += ']';
    }
    out += ",\"features\":[\n";
    return out;
  }
  XmlWriter w;
  if (f == WfsFormat::gml32) {
    w.start("wfs:FeatureCollection")
        .attr("xmlns:wfs", "http://www.opengis.net/wfs/2.0")
        .attr("xmlns:gml", kGml32)
        .attr("xmlns:traverse", kWfsNamespace)
        .attr("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance")
        .attr("xsi:schemaLocation",
              "http://www.opengis.net/wfs/2.0 http://schemas.opengis.net/wfs/2.0/wfs.xsd" +
                  (info.schema_location.empty()
                       ? std::string()
                       : std::string(" ") + kWfsNamespace + " " + info.schema_location))
        .attr("timeStamp", info.timestamp)
        .attr("numberMatched", std::to_string(info.matched))
        .attr("numberReturned", std::to_string(info.returned));
    if (!info.next.empty()) w.attr("next", info.next);
    if (!info.previous.empty()) w.attr("previous", info.previous);
  } else {
    w.start("wfs:FeatureCollection")
        .attr("xmlns:wfs", "http://www.opengis.net/wfs")
        .attr("xmlns:gml", kGml)
        .attr("xmlns:traverse", kWfsNamespace)
        .attr("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance");
    const std::string wfs_xsd = f == WfsFormat::gml2
                                    ? "http://schemas.opengis.net/wfs/1.0.0/WFS-basic.xsd"
                                    : "http://schemas.opengis.net/wfs/1.1.0/wfs.xsd";
    w.attr("xsi:schemaLocation",
           "http://www.opengis.net/wfs " + wfs_xsd +
               (info.schema_location.empty()
                    ? std::string()
                    : std::string(" ") + kWfsNamespace + " " + info.schema_location));
    if (f == WfsFormat::gml311) {
      // For resultType=hits (nothing returned) numberOfFeatures is the number matched.
      const std::int64_t n = info.returned == 0 && no_members ? info.matched : info.returned;
      w.attr("numberOfFeatures", std::to_string(n)).attr("timeStamp", info.timestamp);
    }
    // A GML 2 collection must begin with its bounds; "unknown" lets the head be written before
    // the features are read.
    if (f == WfsFormat::gml2) w.start("gml:boundedBy").element("gml:null", "unknown").end();
  }
  w.raw("\n");
  return w.take();
}

std::string collection_tail(WfsFormat f) {
  return f == WfsFormat::geojson ? "]}\n" : "</wfs:FeatureCollection>\n";
}

std::string feature_collection(WfsFormat f, const CollectionInfo& info,
                               const std::string& members) {
  std::string out = collection_head(f, info, members.empty());
  out.reserve(out.size() + members.size() + 32);
  out += members;
  out += collection_tail(f);
  return out;
}

std::string bare_feature(WfsFormat f, const std::string& feature) {
  if (f == WfsFormat::geojson) return feature + "\n";
  // The feature element declares the namespaces it uses.
  std::string ns = std::string(" xmlns:traverse=\"") + kWfsNamespace + "\" xmlns:gml=\"" +
                   (f == WfsFormat::gml32 ? kGml32 : kGml) + "\"";
  const auto space = feature.find(' ');
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + feature.substr(0, space) + ns +
         feature.substr(space) + "\n";
}

}  // namespace traverse::server
