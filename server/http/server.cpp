// Boost.Beast lives here and nowhere else.
#include "server/http/server.hpp"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/http/span_body.hpp>
#include <charconv>
#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "base/ascii.hpp"
namespace traverse::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(static_cast<long long>(s * 1000));
}

// "1", "0.5": seconds as a person would write them.
std::string seconds(double s) {
  std::string text = std::to_string(s);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text;
}

// The Content-Length a header announces, 0 when it has none that reads as a number.
std::uint64_t announced_length(const http::request_header<>& head) {
  const auto field = head[http::field::content_length];
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), n);
  return ec == std::errc() && end == field.data() + field.size() ? n : 0;
}

// The bytes of request bodies held at once, all connections together: a body is admitted only
// while they fit (HttpSettings::body_memory_bytes), so many large announcements cannot add up.
class BodyBudget {
 public:
  explicit BodyBudget(std::uint64_t cap) : cap_(cap) {}
  bool take(std::uint64_t n) {
    std::uint64_t used = used_.load();
    do {
      if (n > cap_ || used > cap_ - n) return false;
    } while (!used_.compare_exchange_weak(used, used + n));
    return true;
  }
  void give(std::uint64_t n) { used_ -= n; }
  std::uint64_t cap() const { return cap_; }

 private:
  const std::uint64_t cap_;
  std::atomic<std::uint64_t> used_{0};
};

// One request's share of the budget, given back when the request is done with.
class BodyShare {
 public:
  explicit BodyShare(BodyBudget& budget) : budget_(budget) {}
  BodyShare(const BodyShare&) = delete;
  BodyShare& operator=(const BodyShare&) = delete;
  ~BodyShare() { budget_.give(held_); }
  // Holds at least `n` bytes; false when the budget has no room for them.
  bool hold(std::uint64_t n) {
    if (n <= held_) return true;
    if (!budget_.take(n - held_)) return false;
    held_ = n;
    return true;
  }
  // The same for a body whose length is not known ahead (chunked, inflated): held in steps of
  // kStep, so the shared budget is asked once a megabyte, not at every read.
  bool cover(std::uint64_t n) { return n <= held_ || hold(n + kStep); }
  static constexpr std::uint64_t kStep = 1u << 20;

 private:
  BodyBudget& budget_;
  std::uint64_t held_ = 0;
};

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

// RFC 9112 §6.3: a request whose Transfer-Encoding does not end in chunked has a body of unknown
// length, so the server answers 400 and closes; read as "no body", what follows would be taken
// for the next request (smuggled past a proxy that reads it otherwise). Only chunked is spoken.
std::optional<Response> transfer_coding_refusal(const http::request_header<>& head, bool chunked) {
  const auto field = head[http::field::transfer_encoding];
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

Request to_request(const http::request_header<>& req, const std::string& remote) {
  Request r;
  r.method = std::string(req.method_string());
  const std::string_view target(req.target().data(), req.target().size());
  const auto q = target.find('?');
  r.path = url_decode(target.substr(0, q), false);
  if (q != std::string::npos) {
    r.query = parse_query(target.substr(q + 1));
    take_token(r.query, r.query_token);
  }
  r.target = redact_token(target);
  for (const auto& f : req) {
    std::string name = base::lower({f.name_string().data(), f.name_string().size()});
    auto [it, fresh] = r.headers.emplace(name, std::string(f.value()));
    if (!fresh) it->second += ", " + std::string(f.value());
  }
  r.remote = remote;
  return r;
}

template <class Body>
void set_head(http::response<Body>& res, const Response& resp, bool keep_alive) {
  res.set(http::field::server, "traverse");
  if (!resp.content_type.empty()) res.set(http::field::content_type, resp.content_type);
  for (const auto& [k, v] : resp.headers) res.set(k, v);
  res.keep_alive(keep_alive);
}

http::response<http::string_body> to_beast(Response& resp, unsigned version, bool keep_alive) {
  http::response<http::string_body> res{static_cast<http::status>(resp.status), version};
  set_head(res, resp, keep_alive);
  res.body() = std::move(resp.body);  // pages of features are megabytes: never copied
  res.prepare_payload();
  return res;
}

// A shared body (a kept answer) is sent from where it is kept: `resp` must outlive the write.
http::response<http::span_body<const char>> to_beast_shared(const Response& resp, unsigned version,
                                                            bool keep_alive) {
  http::response<http::span_body<const char>> res{static_cast<http::status>(resp.status), version};
  set_head(res, resp, keep_alive);
  res.body() = {resp.shared_body->data(), resp.shared_body->size()};
  res.prepare_payload();
  return res;
}

// Beast's own expiry closes the socket when it fires, and a closed socket cannot carry the 408
// the client is owed. This deadline cancels the pending read instead and leaves the socket open.
// Everything runs on the connection's strand; the generation tells a countdown that fired from
// one already re-armed.
class ReadDeadline {
 public:
  explicit ReadDeadline(const std::shared_ptr<beast::tcp_stream>& stream)
      : stream_(stream), timer_(stream->get_executor()) {}
  ~ReadDeadline() { timer_.cancel(); }

  // (Re)starts the countdown for the next read; the stream's own expiry is off meanwhile.
  void arm(double seconds) {
    stream_->expires_never();
    const unsigned generation = ++state_->generation;
    state_->expired = false;
    timer_.expires_after(ms(seconds));
    timer_.async_wait([stream = stream_, state = state_, generation](boost::system::error_code ec) {
      if (ec || generation != state->generation) return;
      state->expired = true;
      boost::system::error_code ignored;
      stream->socket().cancel(ignored);
    });
  }
  void disarm() {
    ++state_->generation;
    timer_.cancel();
  }
  // A read that ended in operation_aborted because this deadline passed becomes a timeout.
  void classify(boost::system::error_code& ec) const {
    if (ec == asio::error::operation_aborted && state_->expired) ec = beast::error::timeout;
  }

 private:
  struct State {
    unsigned generation = 0;
    bool expired = false;
  };
  std::shared_ptr<beast::tcp_stream> stream_;
  asio::steady_timer timer_;
  std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace

struct HttpServer::Impl {
  HttpSettings settings;
  Admit admit;
  Handler handler;
  RequestLog log;
  ServerLog note;
  asio::io_context io;
  asio::strand<asio::io_context::executor_type> accept_strand = asio::make_strand(io);
  tcp::acceptor acceptor{accept_strand};
  std::atomic<bool> stopping{false};
  std::atomic<int> connections{0};
  // Connections waiting for their next request: closed at once on stop().
  std::mutex idle_mu;
  std::map<long, std::shared_ptr<beast::tcp_stream>> idle;
  long next_connection = 0;
  std::unique_ptr<BodyBudget> budget;
  std::unique_ptr<asio::thread_pool> quick, heavy;  // the lanes (HttpSettings)

  // Runs `work` on a lane's thread and resumes on the connection's strand with its result.
  template <class Work>
  asio::awaitable<std::invoke_result_t<Work&>> in_lane(Lane lane, Work work) {
    auto& pool = lane == Lane::quick ? *quick : *heavy;
    co_return co_await asio::co_spawn(
        pool, [&work]() -> asio::awaitable<std::invoke_result_t<Work&>> { co_return work(); },
        asio::use_awaitable);
  }

  void set_idle(long id, const std::shared_ptr<beast::tcp_stream>& s, bool on) {
    std::lock_guard lock(idle_mu);
    if (on && !stopping)
      idle.emplace(id, s);
    else
      idle.erase(id);
  }

  // Every connection holds a buffer of up to the header limit: past max_connections a new one
  // is told 503 in one non-blocking write and closed, and the ones already open go on.
  bool full = false;
  void turn_away(tcp::socket& socket) {
    static const std::string answer = [] {
      const std::string body =
          R"({"type":"about:blank","title":"Service Unavailable","status":503,)"
          R"("detail":"the server has as many connections open as it allows; try again shortly"})";
      return "HTTP/1.1 503 Service Unavailable\r\nServer: traverse\r\n"
             "Content-Type: application/problem+json\r\nRetry-After: 1\r\nConnection: close\r\n"
             "Content-Length: " +
             std::to_string(body.size()) + "\r\n\r\n" + body;
    }();
    boost::system::error_code ec;
    socket.non_blocking(true, ec);
    if (!ec) socket.write_some(asio::buffer(answer), ec);
    socket.shutdown(tcp::socket::shutdown_both, ec);
    socket.close(ec);
    if (!full && note)
      note("at the connection limit (" + std::to_string(settings.max_connections) +
           ", --max-connections): new connections are answered 503 until some close");
    full = true;
  }

  asio::awaitable<void> accept_loop() {
    bool failing = false;
    for (;;) {
      boost::system::error_code ec;
      // Each connection on its own strand, so stop() can cancel it from another thread.
      tcp::socket socket = co_await acceptor.async_accept(
          asio::make_strand(io), asio::redirect_error(asio::use_awaitable, ec));
      if (ec) {
        if (stopping || ec == asio::error::operation_aborted) co_return;
        // E.g. out of file descriptors: the connection stays in the backlog, so accepting again
        // at once would spin. Keep serving the others, try again shortly, say so once.
        if (!failing && note)
          note("cannot accept connections: " + ec.message() + " (" +
               std::to_string(connections.load()) + " open); trying again every 100 ms");
        failing = true;
        asio::steady_timer pause(accept_strand, std::chrono::milliseconds(100));
        co_await pause.async_wait(asio::redirect_error(asio::use_awaitable, ec));
        continue;
      }
      if (failing && note) note("accepting connections again");
      failing = false;
      if (connections.load() >= settings.max_connections) {
        turn_away(socket);
        continue;
      }
      if (full && note) note("below the connection limit again");
      full = false;
      ++connections;
      auto executor = socket.get_executor();
      asio::co_spawn(executor, serve(std::move(socket)), [this](std::exception_ptr failed) {
        if (!failed || !note) return;
        try {
          std::rethrow_exception(failed);
        } catch (const std::exception& e) {
          note(std::string("a connection failed: ") + e.what());
        }
      });
    }
  }

  // Sends a response the handler did not make (limits, malformed requests) and logs it.
  asio::awaitable<void> refuse(beast::tcp_stream& stream, Request& r, Response resp,
                               unsigned version, Clock::time_point t0) {
    const std::size_t bytes = resp.body.size();
    auto res = to_beast(resp, version, false);
    if (log) log(r, resp.status, bytes, elapsed_ms(t0));
    boost::system::error_code ec;
    stream.expires_after(ms(settings.idle_timeout_s));
    co_await http::async_write(stream, res, asio::redirect_error(asio::use_awaitable, ec));
    if (!ec) co_await linger(stream);
  }

  // A refused client may still be sending its body. Closing now, with its bytes unread, would
  // reset the connection, and a reset can discard the answer before the client reads it. So the
  // sending side is shut first, and what still arrives is read and dropped: until the client
  // closes, a second passes without data, or five seconds in all.
  asio::awaitable<void> linger(beast::tcp_stream& stream) {
    boost::system::error_code ec;
    stream.socket().shutdown(tcp::socket::shutdown_send, ec);
    const auto until = Clock::now() + std::chrono::seconds(5);
    std::vector<char> sink(1 << 16);
    while (!ec && Clock::now() < until) {
      stream.expires_after(
          std::min<Clock::duration>(std::chrono::seconds(1), until - Clock::now()));
      co_await stream.async_read_some(asio::buffer(sink),
                                      asio::redirect_error(asio::use_awaitable, ec));
    }
  }

  // Writes a response whose body is made part by part (Response::stream); each part is made
  // only once the previous one is on its way, so a slow client holds one part, not the page.
  // False when the connection cannot go on (the client left, or the body failed midway).
  asio::awaitable<bool> write_streamed(beast::tcp_stream& stream, Request& request, Response& resp,
                                       unsigned version, bool keep_alive, Clock::time_point t0) {
    const bool chunked = version >= 11;
    http::response<http::empty_body> res{static_cast<http::status>(resp.status), version};
    set_head(res, resp, keep_alive && chunked);  // without chunks, the close ends the body
    if (chunked) res.chunked(true);
    http::response_serializer<http::empty_body> head{res};
    boost::system::error_code ec;
    stream.expires_after(ms(settings.body_timeout_s));
    co_await http::async_write_header(stream, head, asio::redirect_error(asio::use_awaitable, ec));
    if (request.method == "HEAD") {  // the headers only: the page is never read
      resp.stream = nullptr;
      if (log) log(request, resp.status, 0, elapsed_ms(t0));
      co_return !ec;
    }
    std::size_t bytes = 0;
    std::string part;
    int logged_status = resp.status;
    for (bool more = !ec; more;) {
      part.clear();
      try {
        more = co_await in_lane(Lane::heavy, [&] { return resp.stream(part); });
      } catch (const std::exception& e) {
        request.log_note += (request.log_note.empty() ? "" : "; ") +
                            std::string("body failed after ") + std::to_string(bytes) +
                            " bytes: " + e.what();
        ec = asio::error::operation_aborted;
        logged_status = 500;
        break;
      }
      if (part.empty()) continue;
      bytes += part.size();
      stream.expires_after(ms(settings.body_timeout_s));
      if (chunked)
        co_await asio::async_write(stream, http::make_chunk(asio::buffer(part)),
                                   asio::redirect_error(asio::use_awaitable, ec));
      else
        co_await asio::async_write(stream, asio::buffer(part),
                                   asio::redirect_error(asio::use_awaitable, ec));
      if (ec) break;
    }
    // A failed write, of the headers or of a part: the client went away (nginx's 499).
    if (ec && logged_status != 500) logged_status = 499;
    resp.stream = nullptr;  // releases what the body held (a snapshot of the store) at once
    if (log) log(request, logged_status, bytes, elapsed_ms(t0));
    if (ec) {
      // The chunk that ends the body is never sent: the client knows the answer is incomplete.
      boost::system::error_code ignored;
      stream.socket().close(ignored);
      co_return false;
    }
    if (chunked)
      co_await asio::async_write(stream, http::make_chunk_last(),
                                 asio::redirect_error(asio::use_awaitable, ec));
    co_return !ec;
  }

  // What a client learns of a failure of the server's own: that it happened, not its text.
  static Response internal_error() {
    return problem(500, "Internal Server Error",
                   "the server failed to answer this request; the failure is in its log");
  }

  Response body_late() const {
    return problem(408, "Request Timeout",
                   "the body paused for more than " + seconds(settings.body_timeout_s) + " s");
  }

  Response body_slow(std::uint64_t got, double elapsed_s) const {
    return problem(408, "Request Timeout",
                   std::to_string(got) + " bytes of the body arrived in " + seconds(elapsed_s) +
                       " s; this server needs at least " +
                       std::to_string(static_cast<long long>(settings.min_body_bytes_per_s)) +
                       " bytes/s on average");
  }

  Response too_large(std::uint64_t announced, std::uint64_t limit) const {
    const bool upload_limit = limit == settings.max_body_bytes;
    return problem(413, "Payload Too Large",
                   "the body is " + std::to_string(announced) + " bytes; " +
                       (upload_limit ? "this server accepts at most " + std::to_string(limit) +
                                           " (--max-upload-mb)"
                                     : "this resource accepts at most " + std::to_string(limit)));
  }

  Response no_room() const {
    Response resp = problem(503, "Service Unavailable",
                            "the server is receiving as many bodies as its memory budget allows (" +
                                std::to_string(budget->cap() >> 20) +
                                " MB, --body-memory-mb); send it again shortly");
    resp.headers.emplace_back("Retry-After", "5");
    return resp;
  }

  // Why a body read stopped early, when it did.
  enum class BodyEnd { done, paused, slow, too_large, no_room, gone, malformed };

  // How long the next read of a body may take: until it pauses too long, or until its average
  // rate since it began falls below the minimum, once a pause's allowance has passed (so that a
  // pause is always told as one).
  double body_wait(std::uint64_t got, Clock::time_point began, bool& rate_bound) const {
    const double by_rate =
        settings.body_timeout_s + got / settings.min_body_bytes_per_s - elapsed_ms(began) / 1000;
    rate_bound = by_rate < settings.body_timeout_s;
    return std::max(0.001, std::min(settings.body_timeout_s, by_rate));
  }

  // A body of announced length, grown as its bytes arrive (never reserved from the header alone).
  asio::awaitable<BodyEnd> read_sized_body(beast::tcp_stream& stream, beast::flat_buffer& buffer,
                                           ReadDeadline& deadline, std::size_t n,
                                           std::string& body) {
    const auto began = Clock::now();
    const std::size_t have = std::min(buffer.size(), n);
    body.assign(static_cast<const char*>(buffer.data().data()), have);
    buffer.consume(have);
    boost::system::error_code ec;
    bool rate_bound = false;
    for (std::size_t got = have; got < n;) {
      // Room for what comes next: at most as much again as has arrived (1 MB at first).
      if (body.size() == got) body.resize(std::min(n, std::max<std::size_t>(2 * got, 1u << 20)));
      deadline.arm(body_wait(got, began, rate_bound));
      got += co_await stream.async_read_some(asio::buffer(body.data() + got, body.size() - got),
                                             asio::redirect_error(asio::use_awaitable, ec));
      deadline.disarm();
      deadline.classify(ec);
      if (ec) body.resize(got);  // what arrived, for the answer's words
      if (ec == beast::error::timeout) co_return rate_bound ? BodyEnd::slow : BodyEnd::paused;
      if (ec) co_return BodyEnd::gone;  // the client went away mid-body
      if (got == n) body.resize(n);
    }
    co_return BodyEnd::done;
  }

  // A chunked body, through Beast's parser; the budget is held in steps as it grows.
  asio::awaitable<BodyEnd> read_chunked_body(beast::tcp_stream& stream, beast::flat_buffer& buffer,
                                             ReadDeadline& deadline,
                                             http::request_parser<http::empty_body>&& head,
                                             std::uint64_t limit, BodyShare& share,
                                             std::string& body) {
    const auto began = Clock::now();
    http::request_parser<http::string_body> parser(std::move(head));
    parser.body_limit(limit);
    boost::system::error_code ec;
    bool rate_bound = false;
    while (!ec && !parser.is_done()) {
      const std::size_t got = parser.get().body().size();
      if (!share.cover(got)) co_return BodyEnd::no_room;
      deadline.arm(body_wait(got, began, rate_bound));
      co_await http::async_read_some(stream, buffer, parser,
                                     asio::redirect_error(asio::use_awaitable, ec));
      deadline.disarm();
      deadline.classify(ec);
    }
    if (ec == http::error::body_limit) co_return BodyEnd::too_large;
    if (ec == beast::error::timeout) co_return rate_bound ? BodyEnd::slow : BodyEnd::paused;
    if (ec == http::error::partial_message || ec == http::error::end_of_stream ||
        ec == asio::error::eof || ec == asio::error::connection_reset)
      co_return BodyEnd::gone;
    if (ec) co_return BodyEnd::malformed;
    body = std::move(parser.get().body());
    co_return BodyEnd::done;
  }

  // A gzip body is inflated (in the request's lane, after admission), within the route's limit
  // and the budget; nullopt when it is ready for the handler.
  std::optional<Response> decode(Request& request, std::uint64_t limit, BodyShare& share) {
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
        return no_room();
      case Inflated::not_gzip:
        break;
    }
    return problem(400, "Bad Request",
                   "Content-Encoding: gzip, but the body is not a complete gzip stream");
  }

  // `socket` was counted in `connections` when it was accepted.
  asio::awaitable<void> serve(tcp::socket socket) {
    {
      // A response's last segment must not wait for the client's delayed ACK (Nagle): that
      // would add ~40 ms to pages that end in a short segment.
      boost::system::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
    }
    std::string remote;
    {
      boost::system::error_code ec;
      const auto ep = socket.remote_endpoint(ec);
      if (!ec) remote = ep.address().to_string() + ":" + std::to_string(ep.port());
    }
    auto shared = std::make_shared<beast::tcp_stream>(std::move(socket));
    beast::tcp_stream& stream = *shared;
    long id;
    {
      std::lock_guard lock(idle_mu);
      id = next_connection++;
    }
    beast::flat_buffer buffer;
    ReadDeadline deadline(shared);
    bool first = true;
    while (!stopping || first) {
      first = false;
      if (!co_await exchange(stream, buffer, deadline, shared, id, remote)) break;
    }
    set_idle(id, shared, false);
    boost::system::error_code ignored;
    stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
    --connections;
  }

  // How reading a part of a request ended: read; the connection closes with nothing to answer
  // (the client left, or idled out between requests); or refused, with the answer owed.
  struct Outcome {
    enum Kind { read, closed, refused } kind = read;
    Response answer;
  };
  static Outcome closed() { return {Outcome::closed, {}}; }
  static Outcome refused(Response answer) { return {Outcome::refused, std::move(answer)}; }

  // One request and its answer, in the order the protocol takes them: the headers, the
  // admission (from the headers alone), the body, the handler's answer, its write. False when
  // the connection is to close.
  asio::awaitable<bool> exchange(beast::tcp_stream& stream, beast::flat_buffer& buffer,
                                 ReadDeadline& deadline,
                                 const std::shared_ptr<beast::tcp_stream>& shared, long id,
                                 const std::string& remote) {
    http::request_parser<http::empty_body> head;
    Request request;
    Outcome got = co_await read_head(stream, buffer, deadline, shared, id, remote, head, request);
    const auto t0 = Clock::now();
    if (got.kind == Outcome::refused)
      co_await refuse(stream, request, std::move(got.answer), 11, t0);
    if (got.kind != Outcome::read) co_return false;
    const unsigned version = head.get().version();
    const bool asks_keep_alive = head.keep_alive();  // asked before a chunked body takes head
    const bool chunked = head.chunked();
    if (auto refusal = transfer_coding_refusal(head.get(), chunked)) {
      co_await refuse(stream, request, std::move(*refusal), version, t0);
      co_return false;
    }
    const std::uint64_t announced = head.content_length().value_or(0);
    const bool has_body = chunked || announced > 0;
    BodyShare share(*budget);
    Admission admission = co_await admit_head(request, has_body, chunked, announced, share);
    if (admission.refusal && has_body) {  // the body stays unread: the connection must close
      co_await refuse(stream, request, std::move(*admission.refusal), version, t0);
      co_return false;
    }
    if (has_body) {
      got = co_await read_body(stream, buffer, deadline, head, chunked, announced, admission, share,
                               request, t0);
      if (got.kind == Outcome::refused)
        co_await refuse(stream, request, std::move(got.answer), version, t0);
      if (got.kind != Outcome::read) co_return false;
    }
    const bool keep_alive = asks_keep_alive && !stopping;
    request.body_ms = elapsed_ms(t0);
    Response resp;
    if (admission.refusal)
      resp = std::move(*admission.refusal);
    else
      resp = co_await in_lane(admission.lane, [&] { return answer(request, admission, share); });
    co_return co_await write_response(stream, request, resp, version, keep_alive, t0);
  }

  // The request line and headers into `head` and `request`.
  asio::awaitable<Outcome> read_head(beast::tcp_stream& stream, beast::flat_buffer& buffer,
                                     ReadDeadline& deadline,
                                     const std::shared_ptr<beast::tcp_stream>& shared, long id,
                                     const std::string& remote,
                                     http::request_parser<http::empty_body>& head,
                                     Request& request) {
    boost::system::error_code ec;
    head.header_limit(64 * 1024);
    head.body_limit(settings.max_body_bytes);
    deadline.arm(buffer.size() ? settings.header_timeout_s
                               : std::min(settings.idle_timeout_s, settings.header_timeout_s));
    set_idle(id, shared, buffer.size() == 0);
    co_await http::async_read_header(stream, buffer, head,
                                     asio::redirect_error(asio::use_awaitable, ec));
    deadline.disarm();
    deadline.classify(ec);
    set_idle(id, shared, false);
    if (!ec) {
      request = to_request(head.get(), remote);
      co_return Outcome{};
    }
    if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted ||
        ec == asio::error::connection_reset || ec == asio::error::eof ||
        (ec == beast::error::timeout && buffer.size() == 0))
      co_return closed();
    // A refusal's request, for the log: what could be read of it.
    request.method = "?";
    request.target = "?";
    request.remote = remote;
    if (ec == http::error::body_limit) {  // the announced Content-Length is over any route's
      request.method = std::string(head.get().method_string());
      request.target = redact_token(std::string(head.get().target()));
      // The parser stops before the header is done, so its content_length() may not be asked
      // (Beast asserts); the field itself is there and was validated as it was read.
      co_return refused(too_large(announced_length(head.get()), settings.max_body_bytes));
    }
    if (ec == beast::error::timeout)  // headers started, never finished
      co_return refused(problem(408, "Request Timeout",
                                "the request headers did not arrive within " +
                                    seconds(settings.header_timeout_s) + " s"));
    co_return refused(problem(400, "Bad Request", "malformed HTTP request: " + ec.message()));
  }

  // Who asks and what the route takes, from the headers alone: a request that may not send a
  // body, or not one this large, is refused before a byte of it is read.
  asio::awaitable<Admission> admit_head(Request& request, bool has_body, bool chunked,
                                        std::uint64_t announced, BodyShare& share) {
    Admission admission;
    try {
      // (Statements, not a conditional: GCC 12 mishandles co_await inside ?:.)
      if (has_body)
        admission = co_await in_lane(Lane::quick, [&] { return admit(request, true); });
      else
        admission = admit(request, false);
    } catch (const std::exception& e) {
      request.log_note = std::string("admission failed: ") + e.what();
      admission.refusal = internal_error();
    }
    if (!admission.refusal && has_body && announced > admission.body_limit)
      admission.refusal = too_large(announced, admission.body_limit);
    const std::string encoding = request.header("content-encoding");
    if (!admission.refusal && has_body && !encoding.empty() && encoding != "identity" &&
        encoding != "gzip" && encoding != "x-gzip")
      admission.refusal = problem(
          415, "Unsupported Media Type",
          "Content-Encoding '" + encoding.substr(0, 100) + "' is not supported (gzip or identity)");
    if (!admission.refusal && has_body && !(chunked ? share.cover(0) : share.hold(announced)))
      admission.refusal = no_room();
    co_return admission;
  }

  // The admitted body into request.body (a chunked one takes `head` over); a body cut short
  // is not stored. t0: when the headers had arrived.
  asio::awaitable<Outcome> read_body(beast::tcp_stream& stream, beast::flat_buffer& buffer,
                                     ReadDeadline& deadline,
                                     http::request_parser<http::empty_body>& head, bool chunked,
                                     std::uint64_t announced, const Admission& admission,
                                     BodyShare& share, Request& request, Clock::time_point t0) {
    // A client that waits for "100 Continue" before its body (curl does for large bodies)
    // gets it now: it was admitted.
    if (beast::iequals(head.get()[http::field::expect], "100-continue")) {
      http::response<http::empty_body> go{http::status::continue_, head.get().version()};
      stream.expires_after(ms(settings.body_timeout_s));
      boost::system::error_code ec;
      co_await http::async_write(stream, go, asio::redirect_error(asio::use_awaitable, ec));
      if (ec) co_return closed();
    }
    BodyEnd end;
    if (chunked)
      end = co_await read_chunked_body(stream, buffer, deadline, std::move(head),
                                       admission.body_limit, share, request.body);
    else
      end = co_await read_sized_body(stream, buffer, deadline, static_cast<std::size_t>(announced),
                                     request.body);
    switch (end) {
      case BodyEnd::done:
        break;
      case BodyEnd::gone:  // nothing to answer
        if (log) log(request, 400, 0, 0);
        co_return closed();
      case BodyEnd::paused:
        co_return refused(body_late());
      case BodyEnd::slow:
        co_return refused(body_slow(request.body.size(), elapsed_ms(t0) / 1000));
      case BodyEnd::too_large:
        co_return refused(problem(413, "Payload Too Large",
                                  "the body exceeds " + std::to_string(admission.body_limit) +
                                      " bytes, the most this resource accepts"));
      case BodyEnd::no_room:
        co_return refused(no_room());
      case BodyEnd::malformed:
        co_return refused(problem(400, "Bad Request", "malformed chunked body"));
    }
    co_return Outcome{};
  }

  // The handler's answer, on the admitted lane's thread, the body decoded first.
  Response answer(Request& request, const Admission& admission, BodyShare& share) {
    if (auto refusal = decode(request, admission.body_limit, share)) return std::move(*refusal);
    try {
      return handler(request);
    } catch (const std::exception& e) {
      request.log_note = e.what();  // the operator's to read: it may name SQL or files
      return internal_error();
    }
  }

  // Writes the answer; false when the connection is to close.
  asio::awaitable<bool> write_response(beast::tcp_stream& stream, Request& request, Response& resp,
                                       unsigned version, bool keep_alive, Clock::time_point t0) {
    if (resp.stream) {
      if (!co_await write_streamed(stream, request, resp, version, keep_alive, t0)) co_return false;
      co_return keep_alive&& version >= 11;
    }
    const std::size_t bytes = resp.body_size();
    // Logged (and counted) before the write, so that a client's next request already sees it.
    if (log) log(request, resp.status, bytes, elapsed_ms(t0));
    stream.expires_after(ms(settings.body_timeout_s));
    boost::system::error_code ec;
    if (request.method == "HEAD") {  // the headers GET would have, and no body (RFC 9110 9.3.2)
      http::response<http::empty_body> res{static_cast<http::status>(resp.status), version};
      set_head(res, resp, keep_alive);
      res.content_length(bytes);
      co_await http::async_write(stream, res, asio::redirect_error(asio::use_awaitable, ec));
    } else if (resp.shared_body) {
      auto res = to_beast_shared(resp, version, keep_alive);
      co_await http::async_write(stream, res, asio::redirect_error(asio::use_awaitable, ec));
    } else {
      auto res = to_beast(resp, version, keep_alive);
      co_await http::async_write(stream, res, asio::redirect_error(asio::use_awaitable, ec));
    }
    co_return !ec && keep_alive;
  }
};

HttpServer::HttpServer(HttpSettings settings, Admit admit, Handler handler, RequestLog log,
                       ServerLog note)
    : impl_(std::make_unique<Impl>()) {
  impl_->settings = std::move(settings);
  impl_->admit = std::move(admit);
  impl_->handler = std::move(handler);
  impl_->budget = std::make_unique<BodyBudget>(impl_->settings.body_memory_bytes);
  impl_->quick = std::make_unique<asio::thread_pool>(std::max(1, impl_->settings.quick_threads));
  impl_->heavy = std::make_unique<asio::thread_pool>(std::max(1, impl_->settings.heavy_threads));
  impl_->log = std::move(log);
  impl_->note = std::move(note);
}

HttpServer::~HttpServer() = default;

void HttpServer::start() {
  auto& im = *impl_;
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(im.settings.host, ec);
  if (ec) throw std::runtime_error("--listen: '" + im.settings.host + "' is not an IP address");
  const tcp::endpoint ep(address, im.settings.port);
  im.acceptor.open(ep.protocol(), ec);
  if (!ec) im.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) im.acceptor.bind(ep, ec);
  if (!ec) im.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + im.settings.host + ":" +
                             std::to_string(im.settings.port) + ": " + ec.message());
  asio::co_spawn(im.accept_strand, im.accept_loop(), asio::detached);
}

unsigned short HttpServer::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void HttpServer::run() {
  auto& im = *impl_;
  auto guard = asio::make_work_guard(im.io);
  std::vector<std::thread> threads;
  for (int i = 1; i < im.settings.threads; ++i) threads.emplace_back([&] { im.io.run(); });
  // The guard keeps run() going until stop() releases it and the connections have drained.
  asio::steady_timer drain(im.io);
  std::function<void()> watch = [&] {
    drain.expires_after(std::chrono::milliseconds(50));
    drain.async_wait([&](boost::system::error_code) {
      if (im.stopping && im.connections == 0) {
        guard.reset();
        im.io.stop();
        return;
      }
      watch();
    });
  };
  watch();
  im.io.run();
  for (auto& t : threads) t.join();
  im.quick->join();  // every connection has drained: the lanes have nothing left to run
  im.heavy->join();
}

void HttpServer::stop() {
  auto& im = *impl_;
  asio::post(im.accept_strand, [&im] {
    boost::system::error_code ec;
    im.acceptor.close(ec);
    std::lock_guard lock(im.idle_mu);
    im.stopping = true;
    for (auto& [id, s] : im.idle) asio::post(s->get_executor(), [s = s] { s->cancel(); });
    im.idle.clear();
  });
}

}  // namespace traverse::server
