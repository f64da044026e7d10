// export_session: ogr2ogr's engine (GDALVectorTranslate) run on SQL over the stored GeoPackage,
// opened read-only, into a scratch directory; GeoJSON, which needs the steps and the trajectory
// in one FeatureCollection, is copied feature by feature.
#include <gdal.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include "api/zip_writer.hpp"
#include "base/ascii.hpp"
#include "geo/crs.hpp"
#include "server/rest/export.hpp"

#include "db/postgres/connection.hpp"
#include "db/store.hpp"

namespace traverse::server {
namespace {

namespace fs = std::filesystem;

void register_drivers() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// Collects this thread's GDAL failures (warnings, such as shapefile field names shortened to
// ten characters, are expected and dropped) instead of letting GDAL print them.
class GdalErrors {
 public:
  GdalErrors() { CPLPushErrorHandlerEx(&GdalErrors::handle, this); }
  ~GdalErrors() { CPLPopErrorHandler(); }
  GdalErrors(const GdalErrors&) = delete;
  GdalErrors& operator=(const GdalErrors&) = delete;
  const std::string& text() const { return text_; }

 private:
  static void CPL_STDCALL handle(CPLErr level, CPLErrorNum, const char* message) {
    auto* self = static_cast<GdalErrors*>(CPLGetErrorHandlerUserData());
    if (self && level >= CE_Failure && self->text_.size() < 2000)
      self->text_ += (self->text_.empty() ? "" : "; ") + std::string(message ? message : "");
  }
  std::string text_;
};

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(GDALDataset::ToHandle(d)); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// A fresh directory, removed with everything in it when the export ends, however it ends.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& root) {
    std::string tmpl =
        ((root.empty() ? fs::temp_directory_path() : fs::path(root)) / "traverse-export-XXXXXX")
            .string();
    if (!mkdtemp(tmpl.data()))
      throw ExportError(500, "cannot create a scratch directory from " + tmpl);
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw ExportError(500, "GDAL wrote no file " + p.filename().string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// --- What is read: one SQL statement per output layer, in walk order -------------------------

// The SQL of the store GDAL reads: the GeoPackage's (SQLite) or PostgreSQL's. The same columns
// and values from both; only the functions differ.
struct Dialect {
  bool postgres = false;

  // Shapefiles have dates without times, and GDAL writes CSV and KML times as
  // "2026/06/01 09:00:31+00": those get the stored ISO 8601 text instead (PostgreSQL keeps
  // timestamptz, which traverse_iso writes as the GeoPackage stores it).
  std::string time_column(const char* name, bool as_text) const {
    const std::string n = name;
    if (!as_text) return n;
    return postgres ? "traverse_iso(" + n + ") AS " + n : "CAST(" + n + " AS TEXT) AS " + n;
  }
  std::string time_text(const char* name) const {
    return postgres ? "traverse_iso(" + std::string(name) + ")" : name;
  }
  // printf's %.Nf (SQLite) as PostgreSQL's to_char.
  std::string fixed(const char* column, int decimals) const {
    if (!postgres) return column;
    return std::string("to_char(") + column + ", 'FM999999999990." + std::string(decimals, '0') +
           "')";
  }
  // printf (SQLite) or format (PostgreSQL, whose %s stands for the to_char above).
  std::string geometry(const char* type) const { return postgres ? type : ""; }
  // The feature id: GDAL's PostgreSQL driver takes a result column as the FID only under the
  // name ogc_fid (PGSQL_OGR_FID); "fid" would become a field of every exported feature.
  const char* fid() const { return postgres ? "fid AS ogc_fid" : "fid"; }
  std::string printf(std::string pattern, const std::string& args) const {
    if (!postgres) return "printf('" + pattern + "', " + args + ")";
    for (const char* spec : {"%.1f", "%.2f", "%d"})
      for (auto p = pattern.find(spec); p != std::string::npos; p = pattern.find(spec))
        pattern.replace(p, std::string(spec).size(), "%s");
    return "format('" + pattern + "', " + args + ")";
  }
};

// The id was checked by is_session_id: 32 hex digits, nothing to escape.
std::string from(const char* table, const std::string& id) {
  return std::string(" FROM ") + table + " WHERE session_id = '" + id + "'";
}

std::string steps_sql(const Dialect& d, const std::string& id, bool time_as_text) {
  return std::string("SELECT ") + d.fid() + ", geom, session_id, \"index\", t, " +
         d.time_column("time", time_as_text) +
         ", length_m, frequency_hz, azimuth_deg, azimuth_source, motion, disturbed, sigma_e_m, "
         "sigma_n_m, rho_en, altitude_m, vertical_mode, floor, altitude_datum" +
         from("steps", id) + " ORDER BY \"index\"";
}

std::string trajectory_sql(const Dialect& d, const std::string& id, bool time_as_text) {
  return std::string("SELECT ") + d.fid() + ", geom, session_id, device_id, subject_id, " +
         d.time_column("start_time", time_as_text) + ", " +
         d.time_column("end_time", time_as_text) +
         ", distance_m, steps, duration_s, mode, quality" + from("trajectories", id);
}

std::string fixes_sql(const Dialect& d, const std::string& id, bool time_as_text) {
  return std::string("SELECT ") + d.fid() + ", geom, session_id, t, " +
         d.time_column("time", time_as_text) + ", h_acc_m, accepted, reason, innovation_m, alt_m" +
         from("gnss_fixes", id) + " ORDER BY t";
}

std::string control_points_sql(const Dialect& d, const std::string& id) {
  return std::string("SELECT ") + d.fid() + ", geom, session_id, t, name, sigma_m, floor, alt" +
         from("control_points", id) + " ORDER BY t";
}

// GPX: one track, a track point per step; the step's other properties as <extensions>. A
// segment per altitude datum (a real-time walk that reached a known height has two): the
// change of datum is not a climb, and a profile drawn segment by segment does not show one.
std::string gpx_sql(const Dialect& d, const std::string& id) {
  const std::string segment = d.postgres
                                  ? "(altitude_datum IS NOT DISTINCT FROM 'ellipsoid')::integer"
                                  : "(altitude_datum IS 'ellipsoid')";
  return "SELECT geom, 0 AS track_fid, " + segment +
         " AS track_seg_id, "
         "'Traverse session " +
         id +
         "' AS track_name, altitude_m AS ele, time, \"index\", t, length_m, frequency_hz, "
         "azimuth_deg, azimuth_source, motion, disturbed, sigma_e_m, sigma_n_m, rho_en, "
         "vertical_mode, floor, altitude_datum" +
         from("steps", id) + " ORDER BY \"index\"";
}

// KML: the walk as one placemark named after the session, described in words.
std::string kml_trajectory_sql(const Dialect& d, const std::string& id) {
  return "SELECT geom, session_id AS Name, " +
         d.printf("%.1f m in %d steps, %s to %s", d.fixed("distance_m", 1) + ", steps, " +
                                                      d.time_text("start_time") + ", " +
                                                      d.time_text("end_time")) +
         " || coalesce(' (device ' || device_id || ')', '') AS "
         "Description, device_id, subject_id, " +
         d.time_column("start_time", true) + ", " + d.time_column("end_time", true) +
         ", distance_m, steps, duration_s, mode" + from("trajectories", id);
}

std::string kml_steps_sql(const Dialect& d, const std::string& id) {
  return "SELECT geom, 'step ' || \"index\" AS Name, " +
         d.printf("%s: %s, %.2f m towards %.1f°", d.time_text("time") + ", motion, " +
                                                      d.fixed("length_m", 2) + ", " +
                                                      d.fixed("azimuth_deg", 1)) +
         " AS Description, \"index\", t, " + d.time_column("time", true) +
         ", length_m, "
         "frequency_hz, azimuth_deg, azimuth_source, motion, disturbed, sigma_e_m, sigma_n_m, "
         "rho_en, altitude_m, vertical_mode, floor, altitude_datum" +
         from("steps", id) + " ORDER BY \"index\"";
}

// --- The target CRS ---------------------------------------------------------------------------

struct TargetCrs {
  std::string t_srs;  // for -t_srs; "" = keep EPSG:4326
  std::string label;  // "EPSG:2056", or the definition when it has no EPSG code
};

bool is_wgs84(const std::string& crs) {
  return crs.empty() || base::iequals(crs, "EPSG:4326") || base::iequals(crs, "OGC:CRS84") ||
         base::iequals(crs, "CRS84");
}

// The first step's position (lat, lon): the reference of "UTM".
std::pair<double, double> start_of(GDALDataset& src, const std::string& id) {
  OGRLayer* l =
      src.ExecuteSQL(("SELECT geom" + from("steps", id) + " ORDER BY \"index\" LIMIT 1").c_str(),
                     nullptr, nullptr);
  std::optional<std::pair<double, double>> start;
  if (l) {
    std::unique_ptr<OGRFeature> f(l->GetNextFeature());
    const OGRGeometry* g = f ? f->GetGeometryRef() : nullptr;
    if (g && wkbFlatten(g->getGeometryType()) == wkbPoint)
      start = std::make_pair(g->toPoint()->getY(), g->toPoint()->getX());
    src.ReleaseResultSet(l);
  }
  if (!start) throw ExportError(400, "crs: UTM needs the walk's first step, and it has none");
  return *start;
}

TargetCrs target_crs(const ExportRequest& q, GDALDataset& src) {
  if (is_wgs84(q.crs)) return {"", "EPSG:4326"};
  if (export_is_wgs84_only(q.format))
    throw ExportError(400, "crs: the " + std::string(export_format_name(q.format)) +
                               " format is WGS84 longitude/latitude (EPSG:4326) by definition; "
                               "found '" +
                               q.crs + "' (use gpkg, csv, fgb or shp for another CRS)");
  std::string def = q.crs;
  if (base::iequals(def, "UTM")) {
    const auto [lat, lon] = start_of(src, q.session_id);
    def = geo::utm_crs_for(lat, lon);
  }
  // The limitations keep a request from naming a file or a URL for GDAL to read.
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(def.c_str(), OGRSpatialReference::SET_FROM_USER_INPUT_LIMITATIONS) !=
      OGRERR_NONE)
    throw ExportError(400, "crs: PROJ does not know '" + q.crs +
                               "' (expected e.g. EPSG:2056, EPSG:3857, UTM or a WKT/PROJ string)");
  if (!srs.IsProjected() && !srs.IsGeographic())
    throw ExportError(400, "crs: '" + q.crs + "' is neither a geographic nor a projected CRS");
  const char* auth = srs.GetAuthorityName(nullptr);
  const char* code = srs.GetAuthorityCode(nullptr);
  std::string label = auth && code ? std::string(auth) + ":" + code : def;
  return {def, label};
}

// --- Writing ------------------------------------------------------------------------------

struct Layer {
  std::string name, sql;
  // The geometry type to declare (ogr2ogr -nlt) when the source cannot say: a PostgreSQL result
  // set carries none, a GeoPackage's does (Dialect::geometry leaves it empty there).
  std::string geometry;
};

// ogr2ogr: the SQL result into a new dataset at `dest` (returned) or into `into`.
DatasetPtr translate(GDALDataset& src, const std::string& dest, GDALDataset* into,
                     const Layer& layer, std::vector<std::string> args, const TargetCrs& crs) {
  args.insert(args.end(),
              {"-sql", layer.sql, "-nln", layer.name, "-mapFieldType", "Integer64=Integer"});
  if (!crs.t_srs.empty()) args.insert(args.end(), {"-t_srs", crs.t_srs});
  if (!layer.geometry.empty()) args.insert(args.end(), {"-nlt", layer.geometry});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  GdalErrors errors;
  std::unique_ptr<GDALVectorTranslateOptions, decltype(&GDALVectorTranslateOptionsFree)> options(
      GDALVectorTranslateOptionsNew(argv.data(), nullptr), &GDALVectorTranslateOptionsFree);
  if (!options) throw ExportError(500, "GDAL refused the export options: " + errors.text());
  GDALDatasetH source = GDALDataset::ToHandle(&src);
  int usage_error = 0;
  GDALDatasetH out = GDALVectorTranslate(into ? nullptr : dest.c_str(),
                                         into ? GDALDataset::ToHandle(into) : nullptr, 1, &source,
                                         options.get(), &usage_error);
  if (!out || !errors.text().empty()) {
    if (out && !into) GDALClose(out);
    throw ExportError(500, "GDAL could not write the " + layer.name + " layer: " +
                               (errors.text().empty() ? "unknown error" : errors.text()));
  }
  return into ? DatasetPtr() : DatasetPtr(GDALDataset::FromHandle(out));
}

// Several layers into one dataset (GeoPackage, KML), closed before it is read back.
void translate_all(GDALDataset& src, const std::string& dest, const std::vector<Layer>& layers,
                   const std::vector<std::string>& args, const TargetCrs& crs) {
  DatasetPtr out = translate(src, dest, nullptr, layers.front(), args, crs);
  for (std::size_t i = 1; i < layers.size(); ++i)
    translate(src, dest, out.get(), layers[i], {}, crs);
  GdalErrors errors;
  out.reset();  // flushes
  if (!errors.text().empty())
    throw ExportError(500, "GDAL could not finish " + dest + ": " + errors.text());
}

// RFC 7946 GeoJSON: the steps, then the trajectory, in one FeatureCollection; each feature has
// its own layer's properties only.
void write_geojson(GDALDataset& src, const Dialect& d, const std::string& id,
                   const std::string& dest) {
  GdalErrors errors;
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GeoJSON");
  DatasetPtr out(driver ? driver->Create(dest.c_str(), 0, 0, 0, GDT_Unknown, nullptr) : nullptr);
  if (!out) throw ExportError(500, "GDAL could not create the GeoJSON file: " + errors.text());
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  const char* lco[] = {"RFC7946=YES", nullptr};
  OGRLayer* target = out->CreateLayer(id.c_str(), &wgs84, wkbUnknown, const_cast<char**>(lco));
  if (!target) throw ExportError(500, "GDAL could not create the GeoJSON layer: " + errors.text());
  for (const std::string& sql : {steps_sql(d, id, false), trajectory_sql(d, id, false)}) {
    OGRLayer* layer = src.ExecuteSQL(sql.c_str(), nullptr, nullptr);
    if (!layer) throw ExportError(500, "GDAL could not read the session: " + errors.text());
    OGRFeatureDefn* defn = layer->GetLayerDefn();
    std::vector<int> to(static_cast<std::size_t>(defn->GetFieldCount()));
    for (int i = 0; i < defn->GetFieldCount(); ++i) {
      OGRFieldDefn* f = defn->GetFieldDefn(i);
      int j = target->GetLayerDefn()->GetFieldIndex(f->GetNameRef());
      if (j < 0) {
        target->CreateField(f);
        j = target->GetLayerDefn()->GetFieldIndex(f->GetNameRef());
      }
      to[static_cast<std::size_t>(i)] = j;
    }
    for (auto& f : *layer) {
      OGRFeature copy(target->GetLayerDefn());
      copy.SetFrom(f.get(), to.data(), TRUE);
      if (target->CreateFeature(&copy) != OGRERR_NONE) break;
    }
    src.ReleaseResultSet(layer);
    if (!errors.text().empty()) break;
  }
  out.reset();
  if (!errors.text().empty())
    throw ExportError(500, "GDAL could not write GeoJSON: " + errors.text());
}

// The store read-only: GDAL's GeoPackage driver on the file, or its PostgreSQL driver on the
// database ("PG:" and the URI; only the four layers, so that opening lists no other table).
DatasetPtr open_store(const std::string& source, const Dialect& d) {
  GdalErrors errors;
  const char* gpkg[] = {"GPKG", nullptr};
  const char* postgres[] = {"PostgreSQL", nullptr};
  const char* postgres_options[] = {"TABLES=steps,trajectories,gnss_fixes,control_points", nullptr};
  const std::string name = d.postgres ? "PG:" + source : source;
  DatasetPtr src(GDALDataset::FromHandle(
      GDALOpenEx(name.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, d.postgres ? postgres : gpkg,
                 d.postgres ? postgres_options : nullptr, nullptr)));
  if (!src) {
    // GDAL's message may repeat the connection string, password and all.
    const std::string why = d.postgres ? db::pg::redacted(errors.text()) : errors.text();
    throw ExportError(500, "GDAL cannot open the store: " + why);
  }
  return src;
}

// Where the export is written and what it reads from.
struct Export {
  GDALDataset& src;
  const Dialect& dialect;
  const std::string& id;
  const TargetCrs& crs;
  const ScratchDir& scratch;
  std::string in_scratch(const std::string& name) const { return (scratch.path() / name).string(); }
};

// A format GDAL writes as one file: the layers into `file_name`, read back.
ExportedFile one_file(const Export& e, const std::string& file_name, const char* content_type,
                      const std::vector<Layer>& layers, const std::vector<std::string>& args) {
  const std::string dest = e.in_scratch(file_name);
  translate_all(e.src, dest, layers, args, e.crs);
  return {read_file(dest), content_type, file_name, e.crs.label};
}

// A shapefile has one layer: one per layer, their parts zipped together in name order.
ExportedFile zipped_shapefiles(const Export& e) {
  const std::string& id = e.id;
  const std::vector<Layer> layers = {
      {"steps", steps_sql(e.dialect, id, true), e.dialect.geometry("POINTZ")},
      {"trajectory", trajectory_sql(e.dialect, id, true), e.dialect.geometry("LINESTRINGZ")},
      {"gnss_fixes", fixes_sql(e.dialect, id, true), e.dialect.geometry("POINT")},
      {"control_points", control_points_sql(e.dialect, id), e.dialect.geometry("POINT")}};
  for (const Layer& l : layers)
    translate_all(e.src, e.in_scratch(l.name + ".shp"), {l},
                  {"-f", "ESRI Shapefile", "-lco", "ENCODING=UTF-8"}, e.crs);
  std::vector<fs::path> parts;
  for (const auto& entry : fs::directory_iterator(e.scratch.path())) parts.push_back(entry.path());
  std::sort(parts.begin(), parts.end());
  api::ZipWriter zip;
  for (const auto& p : parts) zip.add(p.filename().string(), read_file(p));
  return {zip.finish(), "application/zip", id + ".shp.zip", e.crs.label};
}

ExportedFile write_export(const Export& e, ExportFormat format) {
  const std::string& id = e.id;
  switch (format) {
    case ExportFormat::gpkg:
      return one_file(
          e, id + ".gpkg", "application/geopackage+sqlite3",
          {{"steps", steps_sql(e.dialect, id, false), e.dialect.geometry("POINTZ")},
           {"trajectory", trajectory_sql(e.dialect, id, false), e.dialect.geometry("LINESTRINGZ")},
           {"gnss_fixes", fixes_sql(e.dialect, id, false), e.dialect.geometry("POINT")},
           {"control_points", control_points_sql(e.dialect, id), e.dialect.geometry("POINT")}},
          {"-f", "GPKG"});
    case ExportFormat::gpx:
      return one_file(e, id + ".gpx", "application/gpx+xml",
                      {{"track_points", gpx_sql(e.dialect, id), e.dialect.geometry("POINTZ")}},
                      {"-f", "GPX", "-dsco", "GPX_USE_EXTENSIONS=YES"});
    case ExportFormat::kml:
      return one_file(
          e, id + ".kml", "application/vnd.google-earth.kml+xml",
          {{"trajectory", kml_trajectory_sql(e.dialect, id), e.dialect.geometry("LINESTRINGZ")},
           {"steps", kml_steps_sql(e.dialect, id), e.dialect.geometry("POINTZ")}},
          {"-f", "KML", "-dsco", "AltitudeMode=absolute"});
    case ExportFormat::geojson: {
      const std::string dest = e.in_scratch(id + ".geojson");
      write_geojson(e.src, e.dialect, id, dest);
      return {read_file(dest), "application/geo+json", id + ".geojson", e.crs.label};
    }
    case ExportFormat::csv:
      return one_file(e, id + ".csv", "text/csv",
                      {{"steps", steps_sql(e.dialect, id, true), e.dialect.geometry("POINTZ")}},
                      {"-f", "CSV", "-lco", "GEOMETRY=AS_XYZ", "-lco", "STRING_QUOTING=IF_NEEDED"});
    case ExportFormat::fgb:
      // No spatial index: it would reorder the features, and a walk is read in step order.
      return one_file(e, id + ".fgb", "application/flatgeobuf",
                      {{"steps", steps_sql(e.dialect, id, false), e.dialect.geometry("POINTZ")}},
                      {"-f", "FlatGeobuf", "-lco", "SPATIAL_INDEX=NO"});
    case ExportFormat::shp:
      return zipped_shapefiles(e);
  }
  return {{}, {}, {}, e.crs.label};  // not reached: every format is a case
}

}  // namespace

ExportedFile export_session(const ExportRequest& q) {
  if (!is_session_id(q.session_id))
    throw ExportError(400, "not a session id: '" + q.session_id + "' (expected 32 hex digits)");
  register_drivers();
  const Dialect dialect{db::is_postgres_store(q.source)};
  DatasetPtr src = open_store(q.source, dialect);
  const TargetCrs crs = target_crs(q, *src);
  ScratchDir scratch(q.temp_root);
  return write_export({*src, dialect, q.session_id, crs, scratch}, q.format);
}

}  // namespace traverse::server
