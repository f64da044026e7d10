#pragma once
// DescribeFeatureType: one self-contained XML Schema for the requested feature types, a
// top-level element and a named complexType per type, the geometry as a concrete GML property
// type, the columns as plain xs types (minOccurs 0 where the column may be NULL: the encoders
// leave NULLs out).
#include <string>
#include <vector>

#include "db/feature_query.hpp"
#include "server/wfs/exception.hpp"

namespace traverse::server {

enum class WfsFormat;

// GML 3.2 for gml32, GML 3.1.1 for gml311, GML 2.1.2 for gml2 (gml_schema_base: where the GML
// schemas are imported from, e.g. "http://schemas.opengis.net/gml").
std::string feature_type_xsd(WfsFormat gml, const std::vector<const db::FeatureSchema*>& types,
                             const std::string& gml_schema_base = "http://schemas.opengis.net/gml");

// The xs type of a column ("xs:long", "xs:double", "xs:boolean", "xs:dateTime", "xs:string").
const char* xs_type(db::FeatureColumn::Type t);

}  // namespace traverse::server
