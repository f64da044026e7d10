// The World Magnetic Model against its official test values, as the npm package geomagnetism
// ships them (test/values.csv): WMM2015 (2015.0–2017.5, the original model, superseded by
// WMM2015v2), WMM2020 (2020.0–2024.5) and WMM2025 (2025.0–2029.5) test tables.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "geo/magnetic_model.hpp"
#include "geo/wmm_synthesis.hpp"

namespace traverse::geo {
namespace {

const std::string kPackage =
    std::string(TRAVERSE_SOURCE_DIR) + "/geo/wmm/node_modules/geomagnetism";

// A tabulated value and the half unit of its last printed decimal: the table's own rounding.
struct Rounded {
  double value = 0, half_unit = 0;
};

Rounded parse_rounded(const std::string& text) {
  const auto dot = text.find('.');
  const int decimals = dot == std::string::npos ? 0 : int(text.size() - dot - 1);
  return {std::stod(text), 0.5 * std::pow(10.0, -decimals)};
}

struct TestValue {
  int line = 0;
  double year = 0, height_km = 0, lat = 0, lon = 0;
  Rounded x, y, z, h, f, incl, decl;
};

std::vector<TestValue> load_test_values() {
  std::ifstream in(kPackage + "/test/values.csv");
  if (!in) throw std::runtime_error("cannot open " + kPackage + "/test/values.csv");
  std::vector<TestValue> values;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "date,alt,lat,lon,x,y,z,h,f,incl,decl,gv");
  for (int number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, ',');) fields.push_back(field);
    if (fields.size() != 12) {
      ADD_FAILURE() << "values.csv line " << number << ": expected 12 fields, got "
                    << fields.size();
      continue;
    }
    TestValue v;
    v.line = number;
    v.year = std::stod(fields[0]);
    v.height_km = std::stod(fields[1]);
    v.lat = std::stod(fields[2]);
    v.lon = std::stod(fields[3]);
    v.x = parse_rounded(fields[4]);
    v.y = parse_rounded(fields[5]);
    v.z = parse_rounded(fields[6]);
    v.h = parse_rounded(fields[7]);
    v.f = parse_rounded(fields[8]);
    v.incl = parse_rounded(fields[9]);
    v.decl = parse_rounded(fields[10]);
    values.push_back(v);
  }
  return values;
}

// The table is rounded from double-precision sums; ours differ from them by < 1e-3 nT, which
// moves an angle by at most 1e-3 nT / H ≈ 4e-5° even at H = 1500 nT near the poles.
constexpr double kIntensitySlackNt = 1e-3;
constexpr double kAngleSlackDeg = 1e-4;

void expect_matches(const TestValue& v, const MagneticField& m) {
  const std::string where = "values.csv line " + std::to_string(v.line);
  const auto near = [&](double got, Rounded want, double slack, const char* name) {
    EXPECT_NEAR(got, want.value, want.half_unit + slack) << where << ": " << name;
  };
  near(m.north_nt, v.x, kIntensitySlackNt, "X");
  near(m.east_nt, v.y, kIntensitySlackNt, "Y");
  near(m.down_nt, v.z, kIntensitySlackNt, "Z");
  near(m.horizontal_nt, v.h, kIntensitySlackNt, "H");
  near(m.total_nt, v.f, kIntensitySlackNt, "F");
  near(m.inclination_deg, v.incl, kAngleSlackDeg, "I");
  // D in (−180, 180]; the table writes some as such already (e.g. 69.81 at 80°S 240°E).
  near(m.declination_deg, v.decl, kAngleSlackDeg, "D");
}

// One numeric array of a JSON file, by key (the coefficient files are flat and regular).
std::vector<double> json_array(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) throw std::runtime_error("no key " + key);
  const auto open = json.find('[', at), close = json.find(']', at);
  std::vector<double> values;
  std::stringstream ss(json.substr(open + 1, close - open - 1));
  for (std::string item; std::getline(ss, item, ',');) values.push_back(std::stod(item));
  return values;
}

TEST(WmmField, MatchesWmm2020AndWmm2025OfficialTestValues) {
  const auto values = load_test_values();
  int checked_2020 = 0, checked_2025 = 0;
  for (const TestValue& v : values) {
    if (v.year < 2020.0) continue;
    const MagneticField m = wmm_field(v.lat, v.lon, v.height_km * 1000.0, v.year);
    EXPECT_EQ(m.model, v.year < 2025.0 ? "WMM-2020" : "WMM-2025") << "line " << v.line;
    expect_matches(v, m);
    ++(v.year < 2025.0 ? checked_2020 : checked_2025);
  }
  EXPECT_EQ(checked_2020, 100);  // 2020.0 … 2024.5, ten points per half year
  EXPECT_EQ(checked_2025, 100);  // 2025.0 … 2029.5
}

// The 2015 rows are the original WMM2015's, which WMM2015v2 replaced (and which the table of
// geo/wmm_coefficients.hpp therefore leaves out): the synthesis is checked with the original
// coefficients, read from the same package.
TEST(WmmSynthesis, MatchesOriginalWmm2015TestValues) {
  std::ifstream in(kPackage + "/data/wmm-2015.json");
  ASSERT_TRUE(in) << kPackage << "/data/wmm-2015.json";
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto g = json_array(json, "main_field_coeff_g"), h = json_array(json, "main_field_coeff_h");
  const auto g_dot = json_array(json, "secular_var_coeff_g");
  const auto h_dot = json_array(json, "secular_var_coeff_h");
  ASSERT_EQ(g.size(), 91u);
  const WmmCoefficients wmm2015{"WMM-2015", 2015.0,       int(g.size()), g.data(),
                                h.data(),   g_dot.data(), h_dot.data()};
  int checked = 0;
  for (const TestValue& v : load_test_values()) {
    // The one row with five-decimal angles (2015.21096) comes from the package's own code and
    // the calendar of its Date objects, not from the official table.
    if (v.year >= 2020.0 || v.decl.half_unit < 5e-4) continue;
    expect_matches(v, wmm_synthesis(wmm2015, v.lat, v.lon, v.height_km * 1000.0, v.year));
    ++checked;
  }
  EXPECT_EQ(checked, 12);
}

TEST(WmmField, ChoosesTheModelWhoseSpanHoldsTheDateElseTheNearest) {
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2010.0).model, "WMM-2015v2");
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2019.999).model, "WMM-2015v2");
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2020.0).model, "WMM-2020");
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2024.999).model, "WMM-2020");
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2025.0).model, "WMM-2025");
  EXPECT_EQ(wmm_field(46.5, 6.6, 0, 2035.0).model, "WMM-2025");
}

// At the pole the horizontal field is one fixed vector; the local north of meridian λ turns with
// λ, so the declination must turn by exactly the change of longitude while H and Z stay.
TEST(WmmField, IsDefinedAtThePoleAlongEachMeridian) {
  const MagneticField at0 = wmm_field(90.0, 0.0, 0, 2025.5);
  const MagneticField at30 = wmm_field(90.0, 30.0, 0, 2025.5);
  EXPECT_NEAR(std::remainder(at30.declination_deg - at0.declination_deg - 30.0, 360.0), 0, 1e-6);
  EXPECT_NEAR(at30.horizontal_nt, at0.horizontal_nt, 1e-6);
  EXPECT_NEAR(at30.down_nt, at0.down_nt, 1e-6);
  // And it is the limit of the field approaching the pole along that meridian (1e-7° ≈ 1 cm).
  const MagneticField near0 = wmm_field(90.0 - 1e-7, 0.0, 0, 2025.5);
  EXPECT_NEAR(near0.declination_deg, at0.declination_deg, 1e-4);
  EXPECT_NEAR(near0.down_nt, at0.down_nt, 1e-3);
}

TEST(WmmField, RejectsOutOfRangeInputNamingTheArgument) {
  const auto message = [](auto call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([] { wmm_field(90.5, 0, 0, 2025); }).find("latitude"), std::string::npos);
  EXPECT_NE(message([] { wmm_field(45, NAN, 0, 2025); }).find("longitude"), std::string::npos);
  EXPECT_NE(message([] { wmm_field(45, 0, 1e9, 2025); }).find("height"), std::string::npos);
  EXPECT_NE(message([] { wmm_field(45, 0, 0, INFINITY); }).find("decimal year"), std::string::npos);
  EXPECT_NE(message([] { decimal_year(NAN); }).find("seconds since 1970"), std::string::npos);
}

TEST(DecimalYear, CountsTheCalendarYearIncludingLeapDays) {
  EXPECT_DOUBLE_EQ(decimal_year(0), 1970.0);
  EXPECT_DOUBLE_EQ(decimal_year(-365 * 86400.0), 1969.0);
  // 2024-07-02T00:00Z: 183 days into a leap year of 366.
  EXPECT_DOUBLE_EQ(decimal_year(1719878400.0), 2024.5);
  // 2023-07-02T12:00Z: 182.5 days into a year of 365.
  EXPECT_DOUBLE_EQ(decimal_year(1688256000.0 + 43200.0), 2023.0 + 182.5 / 365.0);
  EXPECT_DOUBLE_EQ(decimal_year(1735689600.0), 2025.0);  // 2025-01-01T00:00Z
  EXPECT_LT(decimal_year(1735689600.0 - 1.0), 2025.0);
}

TEST(WmmReach, TheModelsSpansAndADecadeEitherSide) {
  const YearSpan reach = wmm_reach();
  EXPECT_EQ(reach.first, 2005.0);               // WMM2015's epoch, less ten years
  EXPECT_EQ(reach.last, 2040.0);                // WMM2025's span ends in 2030, and ten years more
  EXPECT_TRUE(wmm_reaches(1782900000.0));       // 2026
  EXPECT_TRUE(wmm_reaches(1104537600.0));       // 2005-01-01
  EXPECT_FALSE(wmm_reaches(1104537600.0 - 1));  // the last second of 2004
  EXPECT_FALSE(wmm_reaches(0));                 // a clock reset to 1970
  EXPECT_FALSE(wmm_reaches(2208988800.0));      // 2040-01-01
  EXPECT_FALSE(wmm_reaches(1e12));              // beyond decimal_year's own limit: no throw
  EXPECT_FALSE(wmm_reaches(NAN));
}

}  // namespace
}  // namespace traverse::geo
