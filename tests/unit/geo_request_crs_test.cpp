// A CRS named by a request: only PROJ's database, of the Earth, in the forms clients write; no
// PROJ string, WKT or file name ever reaches PROJ, and the refusal reads the same whether a file
// it names exists or not.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "geo/crs.hpp"

namespace traverse::geo {
namespace {

std::string refusal(const std::string& crs) {
  try {
    request_crs(crs);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RequestCrs, TheFormsClientsWrite) {
  EXPECT_EQ(request_crs("EPSG:2056"), "EPSG:2056");
  EXPECT_EQ(request_crs(" urn:ogc:def:crs:EPSG::2056 "), "EPSG:2056");
  EXPECT_EQ(request_crs("urn:x-ogc:def:crs:EPSG:4326"), "EPSG:4326");
  EXPECT_EQ(request_crs("http://www.opengis.net/def/crs/EPSG/0/32632"), "EPSG:32632");
  EXPECT_EQ(request_crs("https://www.opengis.net/def/crs/OGC/1.3/CRS84"), "OGC:CRS84");
  EXPECT_EQ(request_crs("urn:ogc:def:crs:OGC:1.3:CRS84"), "OGC:CRS84");
  EXPECT_EQ(request_crs("CRS84"), "OGC:CRS84");
  EXPECT_EQ(request_crs("utm"), "UTM");
  EXPECT_EQ(CrsTransform(request_crs("urn:ogc:def:crs:EPSG::2056")).epsg_code(), 2056);
}

TEST(RequestCrs, NothingThatNamesAFile) {
  for (const char* crs :
       {"+proj=longlat +nadgrids=/etc/shadow", "+init=/etc/passwd:x", "+init=epsg:4326",
        "+proj=utm +zone=32 +geoidgrids=/etc/hostname", "/etc/passwd", "EPSG:2056 +nadgrids=x",
        "GEOGCRS[\"x\",DATUM[\"d\",ELLIPSOID[\"e\",6378137,298.257]],CS[ellipsoidal,2]]",
        "{\"type\":\"GeographicCRS\"}", "WGS 84", "", "EPSG:", ":4326", "EPSG:../../x",
        "urn:ogc:def:crs:EPSG::/etc/passwd", "http://example.org/crs/EPSG/0/4326"}) {
    const std::string why = refusal(crs);
    EXPECT_NE(why.find("is not a CRS name this service reads"), std::string::npos)
        << crs << ": " << why;
  }
  // Whether the file exists or not, the same words but for the name given.
  std::string there = refusal("+proj=longlat +nadgrids=/etc/passwd");
  std::string absent = refusal("+proj=longlat +nadgrids=/no/such/file");
  there.replace(there.find("/etc/passwd"), 11, "F");
  absent.replace(absent.find("/no/such/file"), 13, "F");
  EXPECT_EQ(there, absent);
}

TEST(RequestCrs, OnlyTheDatabaseAndOnlyTheEarth) {
  EXPECT_NE(refusal("EPSG:999999").find("is not a CRS in PROJ's database"), std::string::npos);
  EXPECT_NE(refusal("EPSG:6326").find("is not a CRS in PROJ's database"),
            std::string::npos);  // a datum, not a CRS
  const std::string mars = refusal("IAU_2015:49900");
  EXPECT_NE(mars.find("is a CRS of Mars"), std::string::npos) << mars;
  EXPECT_NE(refusal("urn:ogc:def:crs:IAU_2015::30100").find("Moon"), std::string::npos);
  // A long name is cut in the message.
  EXPECT_LT(refusal(std::string(100000, 'x')).size(), 400u);
}

}  // namespace
}  // namespace traverse::geo
