// Reading the GML geometries of the spatial operators (see gml_geometry.hpp).
#include "server/wfs/gml_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "base/ascii.hpp"
#include "base/number.hpp"
#include "db/shape_intersects.hpp"

namespace traverse::server {
namespace {

// The numbers of a coordinate text (gml:pos, gml:coordinates …), commas read as blanks.
std::vector<double> numbers(std::string_view text, const FilterContext& c, const XmlElement& e) {
  std::vector<double> out;
  std::string t(text);
  for (char& ch : t)
    if (ch == ',') ch = ' ';
  std::istringstream in(t);
  std::string word;
  while (in >> word) {
    const auto v = base::parse_finite(word);
    if (!v) filter_error(c, e, "expected numbers, found '" + word + "'");
    out.push_back(*v);
  }
  return out;
}

// The positions of one GML list (gml:posList, a run of gml:pos, gml:coordinates, gml:coord) in
// the element's CRS axis order.
std::vector<std::array<double, 2>> positions_of(const FilterContext& c, const XmlElement& g,
                                                int dimension) {
  std::vector<std::array<double, 2>> out;
  for (const XmlElement& e : g.children) {
    if (e.name == "posList" || e.name == "pos") {
      int d = dimension;
      if (const std::string* sd = e.attribute("srsDimension"))
        d = std::max(2, std::atoi(sd->c_str()));
      const auto v = numbers(e.text, c, e);
      if (v.size() % static_cast<std::size_t>(d) != 0)
        filter_error(c, e,
                     std::to_string(v.size()) + " numbers are no whole number of positions of " +
                         std::to_string(d));
      for (std::size_t i = 0; i < v.size(); i += static_cast<std::size_t>(d))
        out.push_back({v[i], v[i + 1]});
    } else if (e.name == "coordinates") {  // GML 2: "x,y[,z] x,y[,z] …"
      std::istringstream tuples(e.text);
      std::string tuple;
      while (tuples >> tuple) {
        const auto v = numbers(tuple, c, e);
        if (v.size() < 2) filter_error(c, e, "expected x,y in '" + tuple + "'");
        out.push_back({v[0], v[1]});
      }
    } else if (e.name == "coord") {
      std::array<double, 2> p{};
      for (int i = 0; i < 2; ++i) {
        const XmlElement* a = e.child(i == 0 ? "X" : "Y");
        if (!a) filter_error(c, e, std::string("expected <gml:") + (i == 0 ? "X" : "Y") + ">");
        p[static_cast<std::size_t>(i)] = numbers(a->text, c, *a).at(0);
      }
      out.push_back(p);
    }
  }
  return out;
}

// The rings of the gml:Polygon elements in `g` (itself, or the members of a multi-surface).
void polygon_rings(const FilterContext& c, const XmlElement& g, int dimension,
                   std::vector<std::vector<std::array<double, 2>>>& rings) {
  if (g.name == "Polygon") {
    for (const XmlElement& boundary : g.children) {
      if (boundary.name != "exterior" && boundary.name != "interior" &&
          boundary.name != "outerBoundaryIs" && boundary.name != "innerBoundaryIs")
        continue;
      const XmlElement* ring = boundary.child("LinearRing");
      if (!ring) filter_error(c, boundary, "expected a gml:LinearRing");
      rings.push_back(positions_of(c, *ring, dimension));
    }
    return;
  }
  for (const XmlElement& child : g.children) polygon_rings(c, child, dimension, rings);
}

}  // namespace

CrsName gml_crs(const FilterContext& c, const XmlElement& g) {
  const std::string* srs_name = g.attribute("srsName");
  if (!srs_name || base::trim(*srs_name, base::kXmlSpace).empty()) return c.default_crs;
  if (auto n = parse_crs_name(*srs_name)) return *n;
  filter_error(c, g, "unsupported srsName '" + *srs_name + "'");
}

std::array<double, 4> gml_envelope(const FilterContext& c, const XmlElement& g, int dimension) {
  std::vector<double> coords;
  std::function<void(const XmlElement&)> collect = [&](const XmlElement& e) {
    if (e.name == "lowerCorner" || e.name == "upperCorner" || e.name == "pos" ||
        e.name == "posList" || e.name == "coordinates") {
      const auto v = numbers(e.text, c, e);
      coords.insert(coords.end(), v.begin(), v.end());
    } else if (e.name == "coord") {
      for (const char* axis : {"X", "Y"}) {
        const XmlElement* a = e.child(axis);
        if (!a) filter_error(c, e, std::string("expected <gml:") + axis + ">");
        coords.push_back(numbers(a->text, c, *a).at(0));
      }
    }
    for (const XmlElement& child : e.children) collect(child);
  };
  collect(g);
  if (const std::string* d = g.attribute("srsDimension"))
    dimension = std::max(2, std::atoi(d->c_str()));
  if (coords.size() < 4 || coords.size() % static_cast<std::size_t>(dimension) != 0)
    filter_error(c, g,
                 "expected two or more positions of " + std::to_string(dimension) +
                     " numbers (gml:lowerCorner/upperCorner, gml:pos, gml:posList, "
                     "gml:coordinates)");
  std::array<double, 4> box = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i + 1 < coords.size(); i += static_cast<std::size_t>(dimension)) {
    box[0] = std::min(box[0], coords[i]);
    box[1] = std::min(box[1], coords[i + 1]);
    box[2] = std::max(box[2], coords[i]);
    box[3] = std::max(box[3], coords[i + 1]);
  }
  return box;
}

db::Shape gml_shape(const FilterContext& c, const XmlElement& g, const CrsName& crs) {
  int dimension = 2;
  if (const std::string* d = g.attribute("srsDimension"))
    dimension = std::max(2, std::atoi(d->c_str()));
  db::Shape s;
  const std::string& n = g.name;
  if (n == "Envelope" || n == "Box") {
    const auto b = gml_envelope(c, g, dimension);  // corners in the CRS's axis order
    s.parts = {{{b[0], b[1]}, {b[2], b[1]}, {b[2], b[3]}, {b[0], b[3]}}};
  } else if (n == "Polygon" || n == "MultiPolygon" || n == "MultiSurface") {
    polygon_rings(c, g, dimension, s.parts);
  } else if (n == "LineString" || n == "MultiLineString" || n == "MultiCurve") {
    s.type = db::Shape::Type::line;
    std::function<void(const XmlElement&)> lines = [&](const XmlElement& e) {
      if (e.name == "LineString")
        s.parts.push_back(positions_of(c, e, dimension));
      else
        for (const XmlElement& child : e.children) lines(child);
    };
    lines(g);
  } else if (n == "Point" || n == "MultiPoint") {
    s.type = db::Shape::Type::point;
    std::function<void(const XmlElement&)> points = [&](const XmlElement& e) {
      if (e.name == "Point")
        for (const auto& p : positions_of(c, e, dimension)) s.parts.push_back({p});
      else
        for (const XmlElement& child : e.children) points(child);
    };
    points(g);
  } else {
    filter_error(c, g,
                 "Intersects takes a gml:Envelope, Point, LineString, Polygon, MultiPoint, "
                 "MultiCurve (MultiLineString) or MultiSurface (MultiPolygon)");
  }
  if (s.parts.empty()) filter_error(c, g, "the geometry has no positions");
  if (std::find(c.offered.begin(), c.offered.end(), crs.epsg) == c.offered.end())
    filter_error(c, g, "EPSG:" + std::to_string(crs.epsg) + " is not offered (see OtherCRS)");
  try {
    const CrsMapper mapper(crs.epsg);
    for (auto& part : s.parts)
      for (auto& p : part) {
        if (crs.northing_first) std::swap(p[0], p[1]);
        p = mapper.to_wgs84(p[0], p[1]);
      }
  } catch (const std::invalid_argument& e) {
    filter_error(c, g, e.what());
  }
  try {
    db::shape_envelope(s);  // enough positions per part, all finite
  } catch (const db::QueryError& e) {
    filter_error(c, g, e.what());
  }
  return s;
}

}  // namespace traverse::server
