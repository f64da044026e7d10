// The review page's files (web-dist) and GET /api/v1/config.
#include "server/http/static_files.hpp"

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "server/context.hpp"

#ifndef TRAVERSE_VERSION
#define TRAVERSE_VERSION "0.1.0"
#endif

namespace traverse::server {
namespace fs = std::filesystem;

namespace {

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

bool is_under(const fs::path& file, const fs::path& root) {
  auto f = file.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++f) {
    if (r->empty()) continue;  // a trailing separator of the root
    if (f == file.end() || *f != *r) return false;
  }
  return true;
}

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string body;
  in.seekg(0, std::ios::end);
  body.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  if (!in) return std::nullopt;
  return body;
}

// Size and modification time: changes whenever a build rewrites the file.
std::string etag_of(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime =
      static_cast<unsigned long long>(fs::last_write_time(path, ec).time_since_epoch().count());
  return "\"" + std::to_string(size) + "-" + std::to_string(mtime) + "\"";
}

// "https://tiles.example.org" of "https://tiles.example.org/{z}/{x}/{y}.png".
std::string origin_of(const std::string& url) {
  const auto scheme = url.find("://");
  if (scheme == std::string::npos) return {};
  const auto path = url.find('/', scheme + 3);
  return url.substr(0, path);
}

// The page loads nothing from elsewhere, except the base map's tiles when one is configured.
std::string content_security_policy(const Context& c) {
  std::string img = "'self' data: blob:";
  if (!c.options.basemap_url.empty()) img += " " + origin_of(c.options.basemap_url);
  return "default-src 'self'; img-src " + img +
         "; style-src 'self' 'unsafe-inline'; connect-src 'self'; object-src 'none'; "
         "base-uri 'self'; frame-ancestors 'self'";
}

// The page's own routes have no file extension in their last segment (/sessions/abc-123), and
// no segment that starts with a dot ('..' never falls back to the page).
bool is_page_route(std::string_view path) {
  if (path.find("/.") != std::string_view::npos || path.find('\\') != std::string_view::npos)
    return false;
  const auto slash = path.rfind('/');
  const std::string_view last = slash == std::string_view::npos ? path : path.substr(slash + 1);
  return last.find('.') == std::string_view::npos;
}

Response no_web_root(const Context& c, Request& r, const std::string& root) {
  r.route = "root";
  nlohmann::json j = {
      {"name", "traverse"},
      {"message", "the review page is not installed: no index.html in the web root '" + root +
                      "' (build the traverse_web target, or set --web-dir / TRAVERSE_WEB_DIR)"},
      {"links",
       {{"api", c.base_url + "/api/v1/openapi.json"},
        {"sessions", c.base_url + "/api/v1/sessions"},
        {"health", c.base_url + "/healthz"}}}};
  return json_response(200, j.dump());
}

}  // namespace

std::string static_content_type(std::string_view name) {
  static const std::array<std::pair<std::string_view, std::string_view>, 17> types = {{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".webmanifest", "application/manifest+json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".ico", "image/x-icon"},
      {".webp", "image/webp"},
      {".woff2", "font/woff2"},
      {".woff", "font/woff"},
      {".wasm", "application/wasm"},
      {".txt", "text/plain; charset=utf-8"},
  }};
  for (const auto& [ext, type] : types)
    if (ends_with(name, ext)) return std::string(type);
  return "application/octet-stream";
}

std::optional<std::string> resolve_static_path(const std::string& root, std::string_view url_path) {
  if (root.empty() || url_path.empty() || url_path[0] != '/') return std::nullopt;
  if (url_path.find('\\') != std::string_view::npos ||
      url_path.find('\0') != std::string_view::npos)
    return std::nullopt;
  fs::path p(root);
  std::string_view rest = url_path.substr(1);
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    const std::string_view seg = rest.substr(0, slash);
    rest = slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
    if (seg.empty() || seg == ".") continue;
    if (seg[0] == '.') return std::nullopt;  // '..', and hidden files
    p /= std::string(seg);
  }
  if (url_path.back() == '/' || p == fs::path(root)) p /= "index.html";
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path real = fs::canonical(p, ec);  // follows links: the target must stay inside
  if (ec || !is_under(real, real_root) || !fs::is_regular_file(real, ec)) return std::nullopt;
  return real.string();
}

std::string default_web_dir() {
#ifdef TRAVERSE_WEB_DIST
  if (std::error_code ec; fs::exists(fs::path(TRAVERSE_WEB_DIST) / "index.html", ec))
    return TRAVERSE_WEB_DIST;
#endif
  std::array<char, 4096> exe{};
  const ssize_t n = ::readlink("/proc/self/exe", exe.data(), exe.size() - 1);
  if (n > 0)
    return (fs::path(std::string(exe.data(), static_cast<std::size_t>(n))).parent_path() /
            "web-dist")
        .string();
  return "web-dist";
}

Response handle_config(Context& c, Request& r) {
  r.route = "config";
  if (r.method != "GET") {
    Response resp = problem(405, "Method Not Allowed", r.method + " /api/v1/config: use GET");
    resp.headers.emplace_back("Allow", "GET");
    return resp;
  }
  nlohmann::json j = {
      {"basemap_url", c.options.basemap_url.empty() ? nlohmann::json(nullptr)
                                                    : nlohmann::json(c.options.basemap_url)},
      {"public_read", c.options.public_read},
      {"version", TRAVERSE_VERSION},
      {"max_upload_mb", c.options.max_upload_mb}};
  Response resp = json_response(200, j.dump());
  resp.headers.emplace_back("Cache-Control", "no-cache");
  return resp;
}

Response handle_static(Context& c, Request& r) {
  const std::string root = c.options.web_dir.empty() ? default_web_dir() : c.options.web_dir;
  const auto index = resolve_static_path(root, "/index.html");
  if (r.method != "GET") {
    r.route = "other";
    return problem(404, "Not Found", "no such resource: " + r.method + " " + r.path);
  }
  if (!index) {
    if (r.path == "/" || r.path.empty()) return no_web_root(c, r, root);
    r.route = "other";
    return problem(404, "Not Found", "no such resource: " + r.path);
  }
  auto file = resolve_static_path(root, r.path.empty() ? "/" : r.path);
  if (!file && is_page_route(r.path)) file = index;
  if (!file) {
    r.route = "static";
    return problem(404, "Not Found", "no such file: " + r.path);
  }
  r.route = file == index ? "page" : "static";
  Response resp;
  const bool hashed = r.path.rfind("/assets/", 0) == 0;  // vite names them by content hash
  const std::string etag = etag_of(*file);
  resp.headers.emplace_back("ETag", etag);
  resp.headers.emplace_back("Cache-Control",
                            hashed ? "public, max-age=31536000, immutable" : "no-cache");
  resp.headers.emplace_back("X-Content-Type-Options", "nosniff");
  if (file == index) {
    resp.headers.emplace_back("Content-Security-Policy", content_security_policy(c));
    resp.headers.emplace_back("Referrer-Policy", "same-origin");
  }
  if (r.header("if-none-match") == etag) {
    resp.status = 304;
    resp.content_type.clear();
    return resp;
  }
  auto body = read_file(*file);
  if (!body) return problem(500, "Internal Server Error", "cannot read " + r.path);
  resp.content_type = static_content_type(*file);
  resp.body = std::move(*body);
  return resp;
}

}  // namespace traverse::server
