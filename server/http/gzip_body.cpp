#include "server/http/gzip_body.hpp"

#include <zlib.h>

namespace traverse::server {
namespace {

enum class Inflated { ok, not_gzip, too_large, no_room };

// Inflates a gzip body as a stream, never past `limit` bytes and only while `share` can hold them.
Inflated gunzip(const std::string& in, std::uint64_t limit, BodyShare& share, std::string& out) {
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) return Inflated::not_gzip;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  out.clear();
  char chunk[1 << 16];
  int rc = Z_OK;
  Inflated result = Inflated::not_gzip;
  while (rc != Z_STREAM_END) {
    zs.next_out = reinterpret_cast<Bytef*>(chunk);
    zs.avail_out = sizeof chunk;
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) break;
    const std::size_t n = sizeof chunk - zs.avail_out;
    if (out.size() + n > limit) {
      result = Inflated::too_large;
      break;
    }
    if (!share.cover(in.size() + out.size() + n)) {
      result = Inflated::no_room;
      break;
    }
    out.append(chunk, n);
    if (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0) break;  // truncated
  }
  inflateEnd(&zs);
  if (rc == Z_STREAM_END) result = Inflated::ok;
  return result;
}

}  // namespace

std::optional<Response> decode_body(Request& request, std::uint64_t limit, BodyShare& share) {
  const std::string encoding = request.header("content-encoding");
  if (encoding.empty() || encoding == "identity") return std::nullopt;
  std::string plain;
  switch (gunzip(request.body, limit, share, plain)) {
    case Inflated::ok:
      request.body = std::move(plain);
      request.headers.erase("content-encoding");
      return std::nullopt;
    case Inflated::too_large:
      return problem(413, "Payload Too Large",
                     "the gzip body inflates beyond " + std::to_string(limit) +
                         " bytes, the most this resource accepts");
    case Inflated::no_room:
      return no_room(share.budget());
    case Inflated::not_gzip:
      break;
  }
  return problem(400, "Bad Request",
                 "Content-Encoding: gzip, but the body is not a complete gzip stream");
}

}  // namespace traverse::server
