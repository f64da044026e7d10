#pragma once
// The server's own view of an HTTP exchange, free of Boost.Beast: handlers see a Request and
// return a Response, so that only http/server.cpp compiles Beast.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace traverse::server {

struct Request {
  std::string method;  // "GET", "POST", …
  std::string target;  // as sent, but a ?token= value reads "REDACTED": safe for the log
  std::string path;    // percent-decoded path, without the query
  // Decoded, in order, without `token`: every link and cache key is made from it, so no
  // credential can reach a body, and a kept answer does not depend on who asked.
  std::vector<std::pair<std::string, std::string>> query;
  std::string query_token;  // the ?token= credential (Sensor Logger's push URL), for auth only
  std::map<std::string, std::string> headers;  // names lower-case
  std::string body;                            // decoded (gzip already inflated)
  std::string remote;                          // peer address, for the log
  std::string route;                           // set by the router: the label of the metrics
  std::string log_note;  // set by a handler: appended to the request's log line
  double body_ms = 0;    // how long the body took to arrive

  std::optional<std::string> param(std::string_view name) const;  // first query value
  std::string header(const std::string& lower_name) const;        // "" when absent
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // extra: Location, WWW-Authenticate…
  // A body too large to hold whole (a page of thousands of features) is written as it is made:
  // after the headers, each call appends the next part to `out` (a few hundred KB) and returns
  // false after the last. Sent chunked (HTTP/1.1) or until the connection closes (1.0). A
  // throw mid-body drops the connection, so the client sees a truncated answer, not a short one.
  std::function<bool(std::string& out)> stream;
  // A body kept elsewhere as well (the response cache): sent from there, never copied. When
  // set, `body` is empty.
  std::shared_ptr<const std::string> shared_body;

  std::size_t body_size() const { return shared_body ? shared_body->size() : body.size(); }
};

// RFC 9457 problem document: `detail` names the field, line or sample.
Response problem(int status, std::string_view title, std::string_view detail,
                 std::string_view type = "about:blank");
Response json_response(int status, std::string body);

// Percent-decoding of a path or query component ('+' as space in queries).
std::string url_decode(std::string_view s, bool plus_is_space);
std::vector<std::pair<std::string, std::string>> parse_query(std::string_view q);
std::string url_encode(std::string_view s);

// "token" in any case: the credential's query key, never echoed into a link or a log.
bool is_token_key(std::string_view key);
// The request line's target as it may be written to a log: each token= value replaced.
std::string redact_token(std::string_view target);
// `query` without its token= entries; the first one's value goes to `token`.
void take_token(std::vector<std::pair<std::string, std::string>>& query, std::string& token);

}  // namespace traverse::server
