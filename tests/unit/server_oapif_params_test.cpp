// OGC API – Features parameter parsing: limit, offset, bbox, datetime, CRS URIs, unknown names.
#include <gtest/gtest.h>

#include "base/utc_time.hpp"
#include "server/ogc/params.hpp"

namespace traverse::server::oapif {
namespace {

using Query = std::vector<std::pair<std::string, std::string>>;

TEST(OapifLimit, AcceptsPositiveIntegersAndClampsAboveTheMaximum) {
  EXPECT_EQ(parse_limit("1"), 1);
  EXPECT_EQ(parse_limit("250"), 250);
  EXPECT_EQ(parse_limit("10000"), kMaxLimit);
  EXPECT_EQ(parse_limit("50000"), kMaxLimit);
}

TEST(OapifLimit, RejectsZeroNegativeFractionsAndText) {
  for (const char* bad : {"0", "-5", "2.5", "", "ten", "10 ", "+3", "99999999999999999999"})
    EXPECT_THROW(parse_limit(bad), ParamError) << bad;
  try {
    parse_limit("abc");
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("limit"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'abc'"), std::string::npos);
  }
}

TEST(OapifOffset, AcceptsZeroAndRejectsNegative) {
  EXPECT_EQ(parse_offset("0"), 0);
  EXPECT_EQ(parse_offset("12345"), 12345);
  EXPECT_THROW(parse_offset("-1"), ParamError);
  EXPECT_THROW(parse_offset("1e3"), ParamError);
}

TEST(OapifBbox, FourAndSixNumbers) {
  EXPECT_EQ(parse_bbox("7.1,46.2,7.5,46.9"), (std::array<double, 4>{7.1, 46.2, 7.5, 46.9}));
  // With heights: minx,miny,minz,maxx,maxy,maxz → the 2-D corners.
  EXPECT_EQ(parse_bbox("7.1,46.2,-10,7.5,46.9,3000"),
            (std::array<double, 4>{7.1, 46.2, 7.5, 46.9}));
  EXPECT_EQ(parse_bbox("-180,-90,180,90"), (std::array<double, 4>{-180, -90, 180, 90}));
}

TEST(OapifBbox, RejectsOtherCountsAndNonNumbers) {
  for (const char* bad :
       {"1,2,3", "1,2,3,4,5", "1,2,3,4,5,6,7", "a,b,c,d", "1,2,,4", "", "1,2,3,nan", "1,2,3,inf"})
    EXPECT_THROW(parse_bbox(bad), ParamError) << bad;
}

TEST(OapifBbox, AxisOrderOfTheCrs) {
  const auto& c84 = crs_from_uri("http://www.opengis.net/def/crs/OGC/1.3/CRS84", "bbox-crs");
  const auto& e4326 = crs_from_uri("http://www.opengis.net/def/crs/EPSG/0/4326", "bbox-crs");
  EXPECT_EQ(bbox_to_lon_lat({7.1, 46.2, 7.5, 46.9}, c84),
            (std::array<double, 4>{7.1, 46.2, 7.5, 46.9}));
  // EPSG:4326 is lat/lon (Part 2): the same box sent as lat,lon.
  EXPECT_EQ(bbox_to_lon_lat({46.2, 7.1, 46.9, 7.5}, e4326),
            (std::array<double, 4>{7.1, 46.2, 7.5, 46.9}));
  EXPECT_THROW(bbox_to_lon_lat({7.5, 46.2, 7.1, 46.9}, c84), ParamError);  // antimeridian
  EXPECT_THROW(bbox_to_lon_lat({7.1, 46.9, 7.5, 46.2}, c84), ParamError);  // lat swapped
  EXPECT_THROW(bbox_to_lon_lat({7.1, -95, 7.5, 46.2}, c84), ParamError);   // beyond the pole
}

TEST(OapifDatetime, InstantDateAndIntervals) {
  const double t = base::parse_iso8601_utc("2026-11-20T09:30:00Z");
  auto i = parse_datetime("2026-11-20T09:30:00Z");
  ASSERT_TRUE(i.from && i.to);
  EXPECT_EQ(*i.from, t);
  EXPECT_EQ(*i.to, t);

  i = parse_datetime("2026-11-20T09:30:00Z/2026-11-20T10:30:00Z");
  EXPECT_EQ(*i.from, t);
  EXPECT_EQ(*i.to, t + 3600);

  i = parse_datetime("../2026-11-20T09:30:00Z");
  EXPECT_FALSE(i.from);
  EXPECT_EQ(*i.to, t);
  i = parse_datetime("2026-11-20T09:30:00Z/..");
  EXPECT_EQ(*i.from, t);
  EXPECT_FALSE(i.to);
  i = parse_datetime("/2026-11-20T09:30:00Z");
  EXPECT_FALSE(i.from);
  i = parse_datetime("2026-11-20T09:30:00Z/");
  EXPECT_FALSE(i.to);

  // A date is its whole UTC day.
  i = parse_datetime("2026-11-20");
  const double day = base::parse_iso8601_utc("2026-11-20T00:00:00Z");
  EXPECT_EQ(*i.from, day);
  EXPECT_GT(*i.to, day + 86399);
  EXPECT_LT(*i.to, day + 86400);
}

TEST(OapifDatetime, RejectsMalformedAndReversed) {
  for (const char* bad : {"", "..", "yesterday", "2026-11-20T09:30:00", "2026-13-01", "a/b/c",
                          "2026-11-20T10:00:00Z/2026-11-20T09:00:00Z", "2026-11-20T09:30:00Z/x"})
    EXPECT_THROW(parse_datetime(bad), ParamError) << bad;
}

TEST(OapifCrs, OffersCrs84FirstAndTheRequiredEpsgCodes) {
  const auto& list = service_crs();
  ASSERT_GE(list.size(), 4u);
  EXPECT_EQ(list[0].uri, "http://www.opengis.net/def/crs/OGC/1.3/CRS84");
  EXPECT_FALSE(list[0].lat_first);
  EXPECT_EQ(list[1].uri, "http://www.opengis.net/def/crs/EPSG/0/4326");
  EXPECT_TRUE(list[1].lat_first);
  EXPECT_EQ(list[2].proj, "EPSG:3857");
  EXPECT_EQ(list[3].proj, "EPSG:2056");
}

TEST(OapifCrs, UrisCuriesAndErrors) {
  EXPECT_EQ(crs_from_uri("http://www.opengis.net/def/crs/EPSG/0/2056", "crs").proj, "EPSG:2056");
  EXPECT_EQ(crs_from_uri("https://www.opengis.net/def/crs/EPSG/0/3857", "crs").proj, "EPSG:3857");
  EXPECT_EQ(crs_from_uri("[EPSG:4326]", "crs").proj, "EPSG:4326");
  EXPECT_EQ(crs_from_uri("[OGC:CRS84]", "crs").proj, "OGC:CRS84");
  try {
    crs_from_uri("http://www.opengis.net/def/crs/EPSG/0/9999999", "bbox-crs");
    FAIL();
  } catch (const ParamError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("bbox-crs:", 0), 0u) << m;
    EXPECT_NE(m.find("CRS84"), std::string::npos) << m;
  }
  EXPECT_THROW(crs_from_uri("EPSG:4326", "crs"), ParamError);
}

TEST(OapifItemsParams, DefaultsAndEveryParameter) {
  auto p = parse_items_params({}, {"session_id"});
  EXPECT_EQ(p.limit, kDefaultLimit);
  EXPECT_EQ(p.offset, 0);
  EXPECT_FALSE(p.bbox);
  EXPECT_FALSE(p.datetime);
  EXPECT_EQ(p.crs, &crs84());
  EXPECT_EQ(p.bbox_crs, &crs84());

  p = parse_items_params({{"limit", "20"},
                          {"offset", "40"},
                          {"bbox", "46.2,7.1,46.9,7.5"},
                          {"bbox-crs", "http://www.opengis.net/def/crs/EPSG/0/4326"},
                          {"crs", "http://www.opengis.net/def/crs/EPSG/0/2056"},
                          {"datetime", "2026-11-20T09:30:00Z/.."},
                          {"f", "json"},
                          {"token", "trv_x"},
                          {"session_id", "s1"}},
                         {"session_id", "motion"});
  EXPECT_EQ(p.limit, 20);
  EXPECT_EQ(p.offset, 40);
  ASSERT_TRUE(p.bbox);
  EXPECT_EQ(bbox_to_lon_lat(*p.bbox, *p.bbox_crs), (std::array<double, 4>{7.1, 46.2, 7.5, 46.9}));
  EXPECT_EQ(p.crs->proj, "EPSG:2056");
  ASSERT_TRUE(p.datetime);
  EXPECT_FALSE(p.datetime->to);
  ASSERT_EQ(p.properties.size(), 1u);
  EXPECT_EQ(p.properties[0], (std::pair<std::string, std::string>{"session_id", "s1"}));
}

TEST(OapifItemsParams, UnknownRepeatedAndBadValuesAreErrors) {
  const std::vector<std::string> names = {"session_id"};
  try {
    parse_items_params({{"filter", "x=1"}}, names);
    FAIL();
  } catch (const ParamError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'filter'"), std::string::npos) << m;
    EXPECT_NE(m.find("session_id"), std::string::npos) << m;  // lists what is accepted
  }
  EXPECT_THROW(parse_items_params({{"motion", "walk"}}, names), ParamError);
  EXPECT_THROW(parse_items_params({{"limit", "5"}, {"limit", "6"}}, names), ParamError);
  EXPECT_THROW(parse_items_params({{"limit", "0"}}, names), ParamError);
  EXPECT_THROW(parse_items_params({{"f", "html"}}, names), ParamError);
  EXPECT_THROW(parse_items_params({{"crs", "EPSG:2056"}}, names), ParamError);
}

TEST(OapifFormat, OnlyJson) {
  EXPECT_NO_THROW(check_format({}));
  EXPECT_NO_THROW(check_format({{"f", "json"}, {"x", "y"}}));
  EXPECT_THROW(check_format({{"f", "html"}}), ParamError);
  EXPECT_THROW(check_format({{"f", ""}}), ParamError);
}

}  // namespace
}  // namespace traverse::server::oapif
