// CrsTransform against PROJ's own command-line tools (cs2cs, projinfo, proj from proj-bin),
// run from the test, and meridian convergence against projecting two nearby points.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geo/crs.hpp"
#include "geo/local_tangent_plane.hpp"

namespace traverse::geo {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::optional<std::string> run(const std::string& command) {
  FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r");
  if (!pipe) return std::nullopt;
  std::string out;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  if (pclose(pipe) != 0) return std::nullopt;
  return out;
}

bool have_proj_tools() {
  return run("command -v cs2cs && command -v projinfo && command -v proj").has_value();
}

// cs2cs from WGS84 (lat lon) to `crs`; its output follows the CRS's own axis order.
std::pair<double, double> cs2cs(const std::string& crs, double lat, double lon) {
  std::ostringstream command;
  command.precision(15);
  // A PROJ string goes to cs2cs as separate arguments after "+to".
  const std::string target = crs.find("+proj=") == 0 ? "+to " + crs : "'" + crs + "'";
  command << "echo '" << lat << ' ' << lon << "' | cs2cs -f %.9f EPSG:4326 " << target;
  const auto out = run(command.str());
  if (!out) throw std::runtime_error("cs2cs failed: " + command.str());
  std::istringstream in(*out);
  double a = NAN, b = NAN;
  in >> a >> b;
  if (!in) throw std::runtime_error("cannot read cs2cs output \"" + *out + "\"");
  return {a, b};
}

// The convergence `proj -V` prints for a PROJ projection string at (lon, lat) of its ellipsoid.
double proj_convergence_deg(const std::string& projection, double lon, double lat) {
  std::ostringstream command;
  command.precision(15);
  command << "echo '" << lon << ' ' << lat << "' | proj -V " << projection;
  const auto out = run(command.str());
  if (!out) throw std::runtime_error("proj failed: " + command.str());
  const auto at = out->find("Convergence");
  if (at == std::string::npos) throw std::runtime_error("no convergence in \"" + *out + "\"");
  const auto open = out->find('[', at);
  return std::stod(out->substr(open + 1));
}

std::string projinfo_proj_string(const std::string& crs) {
  const auto out = run("projinfo -o PROJ -q '" + crs + "'");
  if (!out) throw std::runtime_error("projinfo failed for " + crs);
  std::string s = *out;
  for (const std::string drop : {"+type=crs", "\n"}) {
    for (auto at = s.find(drop); at != std::string::npos; at = s.find(drop))
      s.erase(at, drop.size());
  }
  return s;
}

struct Case {
  const char* crs;
  double lat, lon;
  bool axes_swapped;  // cs2cs prints (northing, easting) or (lat, lon) for this CRS
};

TEST(CrsTransform, AgreesWithCs2cs) {
  if (!have_proj_tools()) GTEST_SKIP() << "cs2cs/projinfo/proj (Debian proj-bin) not installed";
  const Case cases[] = {
      {"EPSG:2056", 46.5191, 6.5668, false},      // Lausanne, Swiss LV95
      {"EPSG:32632", 49.4521, 11.0767, false},    // Nuremberg, UTM 32N
      {"EPSG:32756", -33.8688, 151.2093, false},  // Sydney, UTM 56S
      {"EPSG:27700", 51.5007, -0.1246, false},    // London, British National Grid
      {"EPSG:27572", 48.8584, 2.2945, false},     // Paris, NTF (Paris) / Lambert II, grads
      {"EPSG:3857", 49.4521, 11.0767, false},     // web Mercator
      {"EPSG:31467", 53.5511, 9.9937, true},      // Hamburg, DHDN / Gauss-Krüger 3: northing first
      {"OGC:CRS84", 49.4521, 11.0767, false},     // lon, lat
      {"EPSG:4326", 49.4521, 11.0767, true},      // lat, lon in cs2cs; lon, lat here
      {"+proj=utm +zone=32 +datum=WGS84", 49.4521, 11.0767, false},
  };
  for (const Case& c : cases) {
    const CrsTransform t(c.crs);
    const Xy got = t.forward(c.lat, c.lon);
    auto [a, b] = cs2cs(c.crs, c.lat, c.lon);
    if (c.axes_swapped) std::swap(a, b);
    const double tolerance = t.is_geographic() ? 1e-9 : 1e-6;
    EXPECT_NEAR(got.x, a, tolerance) << c.crs;
    EXPECT_NEAR(got.y, b, tolerance) << c.crs;
  }
}

TEST(CrsTransform, UtmMeansTheZoneOfTheReferencePoint) {
  const CrsTransform utm("UTM", 49.4521, 11.0767);
  EXPECT_EQ(utm.definition(), "EPSG:32632");
  EXPECT_EQ(utm.name(), "WGS 84 / UTM zone 32N");
  EXPECT_EQ(utm.epsg_code(), 32632);
  const Xy a = utm.forward(49.4521, 11.0767),
           b = CrsTransform("EPSG:32632").forward(49.4521, 11.0767);
  EXPECT_DOUBLE_EQ(a.x, b.x);
  EXPECT_DOUBLE_EQ(a.y, b.y);
  // Hand values: a point on the central meridian 9°E at the equator is at E = 500 000 m, N = 0.
  const Xy centre = utm.forward(0.0, 9.0);
  EXPECT_NEAR(centre.x, 500000.0, 1e-6);
  EXPECT_NEAR(centre.y, 0.0, 1e-6);
  EXPECT_EQ(CrsTransform("utm", -33.8688, 151.2093).definition(), "EPSG:32756");
}

TEST(UtmCrsFor, PlainSixDegreeZonesAndHemispheres) {
  EXPECT_EQ(utm_crs_for(49.4521, 11.0767), "EPSG:32632");
  EXPECT_EQ(utm_crs_for(-33.8688, 151.2093), "EPSG:32756");
  EXPECT_EQ(utm_crs_for(0.0, 0.0), "EPSG:32631");  // the equator counts as north
  EXPECT_EQ(utm_crs_for(-1e-9, -180.0), "EPSG:32701");
  EXPECT_EQ(utm_crs_for(10.0, 180.0), "EPSG:32601");  // 180°E is 180°W
  EXPECT_EQ(utm_crs_for(10.0, 359.0), "EPSG:32630");  // = 1°W
  EXPECT_EQ(utm_crs_for(10.0, 5.999999), "EPSG:32631");
  EXPECT_EQ(utm_crs_for(10.0, 6.0), "EPSG:32632");
  EXPECT_EQ(utm_crs_for(60.0, 5.0), "EPSG:32631");  // no Norway exception
  EXPECT_EQ(utm_crs_for(10.0, 179.999999), "EPSG:32660");
  EXPECT_THROW(utm_crs_for(91.0, 0.0), std::invalid_argument);
  EXPECT_THROW(utm_crs_for(0.0, NAN), std::invalid_argument);
}

// grid azimuth = true azimuth − γ, with the true direction made exact in the local tangent
// plane (1 m along the azimuth) and its image read from two projected points.
double grid_azimuth_deg(const CrsTransform& t, double lat, double lon, double true_azimuth_deg) {
  const LocalTangentPlane plane(lat, lon, 0);
  const double a = true_azimuth_deg / kDeg;
  const Geodetic ahead = plane.to_geodetic(std::sin(a), std::cos(a), 0);
  const Geodetic behind = plane.to_geodetic(-std::sin(a), -std::cos(a), 0);
  const Xy p = t.forward(ahead.lat_deg, ahead.lon_deg),
           q = t.forward(behind.lat_deg, behind.lon_deg);
  return std::atan2(p.x - q.x, p.y - q.y) * kDeg;
}

TEST(CrsTransform, MeridianConvergenceMakesGridAzimuthTrueAzimuthMinusGamma) {
  struct Point {
    const char* crs;
    double lat, lon;
    double tolerance_deg;  // see below
  };
  // The convergence refers to WGS84 north, whatever the CRS's datum. On WGS84 the tolerance is
  // the differencing error; another datum's geodetic coordinates are not exactly a conformal
  // image of WGS84's (a 3-D similarity between different ellipsoids), which bends directions
  // other than north by a few 1e-7°.
  const Point points[] = {
      {"EPSG:32632", 49.4521, 11.0767, 1e-7},   {"EPSG:32632", 46.5191, 6.5668, 1e-7},
      {"EPSG:32756", -33.8688, 151.2093, 1e-7}, {"EPSG:2056", 46.5191, 6.5668, 2e-6},
      {"EPSG:27700", 57.0, -5.0, 2e-6},         {"EPSG:27572", 48.8584, 6.2945, 2e-6},
  };
  for (const Point& p : points) {
    const CrsTransform t(p.crs);
    const double gamma = t.meridian_convergence_deg(p.lat, p.lon);
    for (const double azimuth : {0.0, 60.0, 135.0, 270.0}) {
      const double grid = grid_azimuth_deg(t, p.lat, p.lon, azimuth);
      EXPECT_NEAR(std::remainder(grid - (azimuth - gamma), 360.0), 0.0, p.tolerance_deg)
          << p.crs << " at " << p.lat << ", " << p.lon << ", true azimuth " << azimuth;
    }
  }
  // DHDN goes through a shift grid (BETA2007) whose interpolation warps angles by up to ~1e-3°
  // over a metre: north is still exact, the other directions only that close.
  const CrsTransform gk("EPSG:31467");
  const double gk_gamma = gk.meridian_convergence_deg(53.5511, 9.9937);
  EXPECT_NEAR(grid_azimuth_deg(gk, 53.5511, 9.9937, 0.0), -gk_gamma, 2e-6);
  EXPECT_NEAR(grid_azimuth_deg(gk, 53.5511, 9.9937, 60.0), 60.0 - gk_gamma, 2e-3);
  // Web Mercator is conformal on a sphere, not on WGS84: only north maps to grid north − γ
  // (here γ = 0: its meridians are parallel lines).
  const CrsTransform web("EPSG:3857");
  EXPECT_NEAR(grid_azimuth_deg(web, 60.0, 25.0, 0.0), -web.meridian_convergence_deg(60.0, 25.0),
              1e-7);
  EXPECT_NEAR(web.meridian_convergence_deg(60.0, 25.0), 0.0, 1e-9);
}

TEST(CrsTransform, MeridianConvergenceSignAndHandValues) {
  const CrsTransform utm32("EPSG:32632");
  // γ ≈ (λ − λ0) sin φ to first order: Nuremberg 2.0767° east of 9°E at 49.45°N → +1.578°.
  EXPECT_NEAR(utm32.meridian_convergence_deg(49.4521, 11.0767), 2.0767 * std::sin(49.4521 / kDeg),
              2e-3);
  EXPECT_LT(utm32.meridian_convergence_deg(49.0, 7.0), 0.0);  // west of the central meridian
  EXPECT_NEAR(utm32.meridian_convergence_deg(30.0, 9.0), 0.0, 1e-9);
  EXPECT_LT(CrsTransform("EPSG:32756").meridian_convergence_deg(-33.8688, 154.0), 0.0);
  EXPECT_EQ(CrsTransform("OGC:CRS84").meridian_convergence_deg(49.0, 7.0), 0.0);
}

TEST(CrsTransform, MeridianConvergenceAgreesWithProjV) {
  if (!have_proj_tools()) GTEST_SKIP() << "cs2cs/projinfo/proj (Debian proj-bin) not installed";
  // UTM on WGS84: the geographic coordinates are the WGS84 ones.
  EXPECT_NEAR(CrsTransform("EPSG:32632").meridian_convergence_deg(49.4521, 11.0767),
              proj_convergence_deg(projinfo_proj_string("EPSG:32632"), 11.0767, 49.4521), 1e-7);
  // LV95 on Bessel 1841: proj -V takes CH1903+ coordinates, which cs2cs gives (lat, lon), and
  // measures from the CH1903+ meridian, which the datum shift turns by 6e-4° at Lausanne.
  const auto [lat, lon] = cs2cs("EPSG:4150", 46.5191, 6.5668);
  EXPECT_NEAR(CrsTransform("EPSG:2056").meridian_convergence_deg(46.5191, 6.5668),
              proj_convergence_deg(projinfo_proj_string("EPSG:2056"), lon, lat), 1e-3);
}

TEST(CrsTransform, DescribesItself) {
  const CrsTransform lv95("EPSG:2056");
  EXPECT_EQ(lv95.name(), "CH1903+ / LV95");
  EXPECT_EQ(lv95.definition(), "EPSG:2056");
  EXPECT_EQ(lv95.epsg_code(), 2056);
  EXPECT_FALSE(lv95.is_geographic());
  EXPECT_EQ(lv95.wkt().rfind("PROJCS[\"CH1903+ / LV95\"", 0), 0u) << lv95.wkt();
  EXPECT_TRUE(CrsTransform("OGC:CRS84").is_geographic());
  EXPECT_TRUE(CrsTransform("EPSG:4326").is_geographic());
  EXPECT_EQ(CrsTransform("+proj=utm +zone=32 +datum=WGS84").epsg_code(), 0);
  // A compound CRS projects like its horizontal part.
  const CrsTransform compound("EPSG:2056+5728");
  EXPECT_FALSE(compound.is_geographic());
  EXPECT_NEAR(compound.forward(46.5191, 6.5668).x, lv95.forward(46.5191, 6.5668).x, 1e-6);
}

std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument";
}

TEST(CrsTransform, InvalidCrsSaysWhichAndWhatProjSaid) {
  const std::string unknown = error_of([] { CrsTransform t("EPSG:99999"); });
  EXPECT_NE(unknown.find("\"EPSG:99999\""), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("PROJ says: "), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("not found"), std::string::npos) << unknown;
  const std::string garbage = error_of([] { CrsTransform t("no such thing"); });
  EXPECT_NE(garbage.find("\"no such thing\""), std::string::npos) << garbage;
  EXPECT_NE(garbage.find("PROJ says: "), std::string::npos) << garbage;
  const std::string geocentric = error_of([] { CrsTransform t("EPSG:4978"); });
  EXPECT_NE(geocentric.find("geocentric"), std::string::npos) << geocentric;
  EXPECT_NE(error_of([] { CrsTransform t("UTM"); }).find("reference point"), std::string::npos);
  EXPECT_NE(error_of([] { CrsTransform t(""); }).find("empty"), std::string::npos);
  const CrsTransform utm("EPSG:32632");
  EXPECT_NE(error_of([&] { utm.forward(95, 0); }).find("lat=95"), std::string::npos);
}

TEST(CrsTransform, ANameMustBeACrsNameNotPartOfOne) {
  // PROJ alone takes "FOO" for Amersfoort and a mistyped "CH1903+ / LV9" for LV95.
  const std::string foo = error_of([] { CrsTransform t("FOO"); });
  EXPECT_NE(foo.find("no CRS has that name"), std::string::npos) << foo;
  EXPECT_NE(foo.find("\"Amersfoort\" (EPSG:4289)"), std::string::npos) << foo;
  const std::string typo = error_of([] { CrsTransform t("CH1903+ / LV9"); });
  EXPECT_NE(typo.find("\"CH1903+ / LV95\" (EPSG:2056)"), std::string::npos) << typo;
  EXPECT_EQ(CrsTransform("CH1903+ / LV95").epsg_code(), 2056);
  EXPECT_EQ(CrsTransform("wgs 84").epsg_code(), 4326);  // names are matched whatever the case
  EXPECT_EQ(CrsTransform("+proj=utm +zone=32 +datum=WGS84").epsg_code(), 0);
}

TEST(CrsTransform, InverseUndoesForward) {
  for (const char* crs : {"EPSG:2056", "EPSG:3857", "EPSG:32632", "EPSG:4326"}) {
    const CrsTransform t(crs);
    const Xy xy = t.forward(46.95, 7.45);
    const LatLon back = t.inverse(xy.x, xy.y);
    EXPECT_NEAR(back.lat_deg, 46.95, 1e-7) << crs;  // 1 cm: LV95's datum shift
    EXPECT_NEAR(back.lon_deg, 7.45, 1e-7) << crs;
  }
  // Hand value: LV95's false origin (Bern's old observatory) is E 2 600 000, N 1 200 000.
  const LatLon bern = CrsTransform("EPSG:2056").inverse(2600000.0, 1200000.0);
  EXPECT_NEAR(bern.lat_deg, 46.9511, 1e-3);
  EXPECT_NEAR(bern.lon_deg, 7.4386, 1e-3);
  EXPECT_NE(error_of([] { CrsTransform("EPSG:3857").inverse(NAN, 0); }).find("finite"),
            std::string::npos);
}

}  // namespace
}  // namespace traverse::geo
