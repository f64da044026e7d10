#include "server/http/auth.hpp"

#include <fstream>
#include <random>
#include <stdexcept>

#include "base/ascii.hpp"

namespace traverse::server {
namespace {

std::string base64_decode(std::string_view in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  std::string out;
  int bits = 0, acc = 0;
  for (const char c : in) {
    if (c == '=') break;
    const int v = value(c);
    if (v < 0) return {};
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

}  // namespace

std::string request_token(const Request& r) {
  const std::string auth = r.header("authorization");
  if (base::istarts_with(auth, "bearer ")) return auth.substr(7);
  if (base::istarts_with(auth, "basic ")) {
    const std::string pair = base64_decode(auth.substr(6));
    const auto colon = pair.find(':');
    return colon == std::string::npos ? pair : pair.substr(colon + 1);
  }
  return r.query_token;
}

std::optional<Response> authorize(const Request& r, const db::Accounts& accounts, Access need,
                                  bool public_read, db::TokenRecord* who) {
  if (need == Access::read && public_read) return std::nullopt;
  const std::string token = request_token(r);
  auto unauthorized = [](std::string detail) {
    Response resp = problem(401, "Unauthorized", detail);
    resp.headers.emplace_back("WWW-Authenticate",
                              "Basic realm=\"traverse\", Bearer realm=\"traverse\"");
    return resp;
  };
  if (token.empty())
    return unauthorized(
        "this request needs a token: Authorization: Bearer TOKEN, HTTP Basic with the token as "
        "password, or ?token=TOKEN");
  const auto record = accounts.find_token(token);
  if (!record) return unauthorized("the token is not known or was revoked");
  const db::Role role = record->role;
  const bool ok = role == db::Role::admin || (need == Access::read && role == db::Role::reader) ||
                  (need == Access::upload && role == db::Role::device);
  if (ok) {
    if (who) *who = *record;
    return std::nullopt;
  }
  const char* needed = need == Access::read     ? "a reader or admin"
                       : need == Access::upload ? "a device or admin"
                                                : "an admin";
  return problem(403, "Forbidden",
                 "token '" + record->name + "' has the role " + std::string(to_string(role)) +
                     "; this request needs " + needed + " token");
}

std::string upload_scope(const db::TokenRecord& uploader) {
  return uploader.role == db::Role::device ? uploader.id : std::string();
}

std::string new_token() {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::random_device rd;  // /dev/urandom on Linux
  std::string t = "trv_";
  for (int i = 0; i < 43; ++i) t.push_back(alphabet[rd() % 64]);
  return t;
}

}  // namespace traverse::server
