#pragma once
// A request body sent with Content-Encoding: gzip, inflated as a stream in the request's lane
// (after admission), never past its route's limit and only while the body budget has room.
#include <cstdint>
#include <optional>
#include <string>

#include "server/http/http.hpp"
#include "server/http/limits.hpp"

namespace traverse::server {

// request.body decoded as its Content-Encoding says (identity or gzip, as admitted): nullopt when
// it is ready for the handler, else the answer (413, 503, or 400 for a broken gzip stream).
std::optional<Response> decode_body(Request& request, std::uint64_t limit, BodyShare& share);

}  // namespace traverse::server
