#pragma once
// The GML geometries the spatial operators of a filter take (BBOX, Intersects; FES 2.0 with GML
// 3.2, Filter 1.1 with GML 3.1.1, Filter 1.0 with GML 2), read into the store's terms.
//
// Read: gml:Envelope and gml:Box; gml:Point, gml:LineString, gml:Polygon (gml:exterior and
// gml:interior, or GML 2's gml:outerBoundaryIs and gml:innerBoundaryIs, each a gml:LinearRing);
// gml:MultiPoint, gml:MultiCurve (gml:MultiLineString) and gml:MultiSurface (gml:MultiPolygon).
// Positions as gml:lowerCorner/upperCorner, gml:pos, gml:posList, gml:coordinates
// ("x,y[,z] …") or gml:coord (gml:X, gml:Y), with srsDimension 2 or more (only the first two
// numbers of a position are kept). The CRS is the geometry's srsName, else the request's.
//
// Refused, with InvalidParameterValue naming the element and its line (filter_error): any other
// geometry (gml:Curve, gml:Surface, arcs …), a number that is not finite, a list that is no
// whole number of positions, a geometry without positions, an unsupported srsName, a CRS not
// offered, and a position PROJ cannot bring to lon/lat.
#include <array>

#include "db/feature_query.hpp"
#include "server/wfs/crs.hpp"
#include "server/wfs/filter.hpp"
#include "server/wfs/xml.hpp"

namespace traverse::server {

// The CRS of a geometry: its srsName, else the context's default.
CrsName gml_crs(const FilterContext& c, const XmlElement& g);

// The envelope (in the element's own CRS and axis order) of a GML geometry or envelope: the
// least and greatest first and second coordinates. `dimension`: the numbers per position when
// the element does not say (srsDimension).
std::array<double, 4> gml_envelope(const FilterContext& c, const XmlElement& g, int dimension);

// Intersects' operand, exactly, as a shape in lon/lat (EPSG:4326, longitude first); `crs` is the
// geometry's (gml_crs).
db::Shape gml_shape(const FilterContext& c, const XmlElement& g, const CrsName& crs);

}  // namespace traverse::server
