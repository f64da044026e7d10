// The export route: parameters checked, the session looked up, the file written by
// export_session (export_gdal.cpp) and handed back as an attachment.
#include "server/rest/export.hpp"

#include <array>
#include <chrono>
#include <filesystem>

#include "geo/crs.hpp"
#include "server/http/auth.hpp"

namespace traverse::server {
namespace {

struct FormatInfo {
  ExportFormat format;
  std::string_view name;
};
constexpr std::array<FormatInfo, 7> kFormats = {{{ExportFormat::gpkg, "gpkg"},
                                                 {ExportFormat::gpx, "gpx"},
                                                 {ExportFormat::kml, "kml"},
                                                 {ExportFormat::geojson, "geojson"},
                                                 {ExportFormat::csv, "csv"},
                                                 {ExportFormat::fgb, "fgb"},
                                                 {ExportFormat::shp, "shp"}}};

}  // namespace

std::optional<ExportFormat> export_format_from(std::string_view name) {
  for (const auto& f : kFormats)
    if (f.name == name) return f.format;
  return std::nullopt;
}

std::string_view export_format_name(ExportFormat f) {
  for (const auto& i : kFormats)
    if (i.format == f) return i.name;
  return "?";
}

std::string export_format_list() {
  std::string s;
  for (const auto& f : kFormats) s += (s.empty() ? "" : ", ") + std::string(f.name);
  return s;
}

bool export_is_wgs84_only(ExportFormat f) {
  return f == ExportFormat::gpx || f == ExportFormat::kml || f == ExportFormat::geojson;
}

bool is_session_id(std::string_view id) {
  if (id.size() != 32) return false;
  for (char ch : id)
    if (!((ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f'))) return false;
  return true;
}

Response handle_export(Context& c, Request& r, const std::string& id) {
  r.route = "export";
  if (r.method != "GET") return problem(405, "Method Not Allowed", "use GET");
  if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
  for (const auto& [k, v] : r.query)
    if (k != "format" && k != "crs" && k != "token")
      return problem(400, "Bad Request",
                     "unknown parameter '" + k + "' (expected format and optionally crs)");
  const std::string format_name = r.param("format").value_or("");
  const auto format = export_format_from(format_name);
  if (!format)
    return problem(
        400, "Bad Request",
        "format: expected one of " + export_format_list() +
            (format_name.empty() ? std::string(", found none") : ", found '" + format_name + "'"));
  // No session can have another shape of id, and the id goes into OGR SQL below.
  if (!is_session_id(id)) return problem(404, "Not Found", "no session with id '" + id + "'");
  const auto s = c.store.session(id);
  if (!s) return problem(404, "Not Found", "no session with id '" + id + "'");
  // A live session's partial result may be a trajectory without steps yet.
  const bool no_result = c.store.count_features("trajectories", id) == 0;
  if (no_result || c.store.count_features("steps", id) == 0)
    return problem(409, "Conflict",
                   "session " + id + (no_result ? " has no result" : " has no steps") +
                       " to export yet (status " + std::string(db::to_string(s->status)) +
                       (s->error.empty() ? "" : ": " + s->error) + ")");

  ExportRequest q;
  q.source = !c.options.store.empty()
                 ? c.options.store
                 : (std::filesystem::path(c.options.data_dir) / "traverse.gpkg").string();
  q.session_id = id;
  q.format = *format;
  if (const auto crs = r.param("crs"); crs && !crs->empty()) {
    try {
      q.crs = geo::request_crs(*crs);  // before GDAL or PROJ reads anything of it
    } catch (const std::invalid_argument& e) {
      return problem(400, "Bad Request", std::string("crs: ") + e.what());
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  ExportedFile file;
  try {
    file = export_session(q);
  } catch (const ExportError& e) {
    if (e.status() == 400) return problem(400, "Bad Request", e.what());
    // GDAL's words name the server's files: the log has them, the client not.
    r.log_note = std::string("export failed: ") + e.what();
    return problem(e.status(), "Internal Server Error",
                   "the export failed inside the server (the server's log says why)");
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.log_note = "export " + format_name + " " + file.crs + " " +
               std::to_string(static_cast<int>(ms)) + " ms, " +
               std::to_string(file.bytes.size() / 1024) + " KiB";
  Response resp;
  resp.content_type = file.content_type;
  resp.body = std::move(file.bytes);
  resp.headers.emplace_back("Content-Disposition",
                            "attachment; filename=\"" + file.file_name + "\"");
  // As OGC API – Features names it (lon/lat order for WGS84 is CRS84).
  if (file.crs == "EPSG:4326")
    resp.headers.emplace_back("Content-Crs", "<http://www.opengis.net/def/crs/OGC/1.3/CRS84>");
  else if (file.crs.rfind("EPSG:", 0) == 0)
    resp.headers.emplace_back("Content-Crs",
                              "<http://www.opengis.net/def/crs/EPSG/0/" + file.crs.substr(5) + ">");
  return resp;
}

}  // namespace traverse::server
