#include "server/http/limits.hpp"

#include <algorithm>

#include "base/ascii.hpp"

namespace traverse::server {

double body_wait(const HttpSettings& s, std::uint64_t got,
                 std::chrono::steady_clock::time_point began, bool& rate_bound) {
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  const double by_rate = s.body_timeout_s + got / s.min_body_bytes_per_s - elapsed_ms / 1000;
  rate_bound = by_rate < s.body_timeout_s;
  return std::max(0.001, std::min(s.body_timeout_s, by_rate));
}

std::string seconds(double s) {
  std::string text = std::to_string(s);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text;
}

std::optional<Response> transfer_coding_refusal(std::string_view field, bool chunked) {
  if (field.empty()) return std::nullopt;
  std::string codings(field);
  if (!chunked)
    return problem(400, "Bad Request",
                   "Transfer-Encoding '" + codings.substr(0, 100) +
                       "' does not end in chunked, so the body's length is unknown (RFC 9112 "
                       "6.3); send Content-Length, or chunked as the last coding");
  codings = base::lower(codings);
  codings.erase(
      std::remove_if(codings.begin(), codings.end(), [](char c) { return c == ' ' || c == '\t'; }),
      codings.end());
  if (codings != "chunked")
    return problem(501, "Not Implemented",
                   "Transfer-Encoding '" + std::string(field.substr(0, 100)) +
                       "': this server decodes chunked only (use Content-Encoding: gzip to "
                       "compress a body)");
  return std::nullopt;
}

Response internal_error() {
  return problem(500, "Internal Server Error",
                 "the server failed to answer this request; the failure is in its log");
}

Response headers_late(const HttpSettings& s) {
  return problem(408, "Request Timeout",
                 "the request headers did not arrive within " + seconds(s.header_timeout_s) + " s");
}

Response body_late(const HttpSettings& s) {
  return problem(408, "Request Timeout",
                 "the body paused for more than " + seconds(s.body_timeout_s) + " s");
}

Response body_slow(const HttpSettings& s, std::uint64_t got, double elapsed_s) {
  return problem(408, "Request Timeout",
                 std::to_string(got) + " bytes of the body arrived in " + seconds(elapsed_s) +
                     " s; this server needs at least " +
                     std::to_string(static_cast<long long>(s.min_body_bytes_per_s)) +
                     " bytes/s on average");
}

Response too_large(const HttpSettings& s, std::uint64_t announced, std::uint64_t limit) {
  const bool upload_limit = limit == s.max_body_bytes;
  return problem(413, "Payload Too Large",
                 "the body is " + std::to_string(announced) + " bytes; " +
                     (upload_limit ? "this server accepts at most " + std::to_string(limit) +
                                         " (--max-upload-mb)"
                                   : "this resource accepts at most " + std::to_string(limit)));
}

Response no_room(const BodyBudget& budget) {
  Response resp = problem(503, "Service Unavailable",
                          "the server is receiving as many bodies as its memory budget allows (" +
                              std::to_string(budget.cap() >> 20) +
                              " MB, --body-memory-mb); send it again shortly");
  resp.headers.emplace_back("Retry-After", "5");
  return resp;
}

const std::string& connection_limit_answer() {
  static const std::string answer = [] {
    const std::string body =
        R"({"type":"about:blank","title":"Service Unavailable","status":503,)"
        R"("detail":"the server has as many connections open as it allows; try again shortly"})";
    return "HTTP/1.1 503 Service Unavailable\r\nServer: traverse\r\n"
           "Content-Type: application/problem+json\r\nRetry-After: 1\r\nConnection: close\r\n"
           "Content-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return answer;
}

}  // namespace traverse::server
