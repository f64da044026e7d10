#pragma once
// The review page: the files `npm run build` wrote (web/ → web-dist), served to browsers, and the
// small configuration document the page reads first (GET /api/v1/config).
#include <optional>
#include <string>
#include <string_view>

#include "server/http/http.hpp"

namespace traverse::server {

struct Context;

// GET of any path that no other handler takes: a file under the web root, else index.html for
// the page's own routes (/, /sessions/{id}), else 404. Hashed assets (/assets/…) are cached for a
// year; index.html is revalidated with its ETag. Without a web root, a JSON answer says so.
Response handle_static(Context& c, Request& r);

// GET /api/v1/config, unauthenticated: {"basemap_url", "public_read", "version"}.
Response handle_config(Context& c, Request& r);

// The file a URL path names under `root`, or nothing when the path leaves the root ('..', a
// backslash, a NUL byte, a symbolic link pointing outside) or names no regular file.
std::optional<std::string> resolve_static_path(const std::string& root, std::string_view url_path);

// "text/html; charset=utf-8" for index.html, "application/javascript" for .js, …
std::string static_content_type(std::string_view file_name);

// The web root when none is configured: the build's web-dist when it exists (compiled in), else
// web-dist beside the executable.
std::string default_web_dir();

}  // namespace traverse::server
