// Boost.Beast lives here and nowhere else.
#include "server/http/server.hpp"

#include <algorithm>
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
#include <optional>
#include <vector>

#include "base/ascii.hpp"
#include "server/http/gzip_body.hpp"
#include "server/http/limits.hpp"
#include "server/http/listener.hpp"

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

// The Content-Length a header announces, 0 when it has none that reads as a number.
std::uint64_t announced_length(const http::request_header<>& head) {
  const auto field = head[http::field::content_length];
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), n);
  return ec == std::errc() && end == field.data() + field.size() ? n : 0;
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
  Impl(HttpSettings s, Admit a, Handler h, RequestLog l, ServerLog n)
      : settings(std::move(s)),
        admit(std::move(a)),
        handler(std::move(h)),
        log(std::move(l)),
        listener(settings.max_connections, std::move(n)),
        budget(settings.body_memory_bytes),
        quick(std::max(1, settings.quick_threads)),
        heavy(std::max(1, settings.heavy_threads)) {}

  HttpSettings settings;
  Admit admit;
  Handler handler;
  RequestLog log;
  Listener listener;
  BodyBudget budget;
  asio::thread_pool quick, heavy;  // the lanes (HttpSettings)

  // Runs `work` on a lane's thread and resumes on the connection's strand with its result.
  template <class Work>
  asio::awaitable<std::invoke_result_t<Work&>> in_lane(Lane lane, Work work) {
    auto& pool = lane == Lane::quick ? quick : heavy;
    co_return co_await asio::co_spawn(
        pool, [&work]() -> asio::awaitable<std::invoke_result_t<Work&>> { co_return work(); },
        asio::use_awaitable);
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

  // Why a body read stopped early, when it did.
  enum class BodyEnd { done, paused, slow, too_large, no_room, gone, malformed };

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
      deadline.arm(body_wait(settings, got, began, rate_bound));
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
      deadline.arm(body_wait(settings, got, began, rate_bound));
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

  // `socket` was counted by the listener when it was accepted (listener.closed() uncounts it).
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
    const long id = listener.enrol();
    beast::flat_buffer buffer;
    ReadDeadline deadline(shared);
    bool first = true;
    while (!listener.stopping() || first) {
      first = false;
      if (!co_await exchange(stream, buffer, deadline, shared, id, remote)) break;
    }
    listener.busy(id);
    boost::system::error_code ignored;
    stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
    listener.closed();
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
    const auto coding = head.get()[http::field::transfer_encoding];
    if (auto refusal =
            transfer_coding_refusal(std::string_view(coding.data(), coding.size()), chunked)) {
      co_await refuse(stream, request, std::move(*refusal), version, t0);
      co_return false;
    }
    const std::uint64_t announced = head.content_length().value_or(0);
    const bool has_body = chunked || announced > 0;
    BodyShare share(budget);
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
    const bool keep_alive = asks_keep_alive && !listener.stopping();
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
    if (buffer.size() == 0)
      listener.idle(
          id, [shared] { asio::post(shared->get_executor(), [s = shared] { s->cancel(); }); });
    else
      listener.busy(id);
    co_await http::async_read_header(stream, buffer, head,
                                     asio::redirect_error(asio::use_awaitable, ec));
    deadline.disarm();
    deadline.classify(ec);
    listener.busy(id);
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
      co_return refused(too_large(settings, announced_length(head.get()), settings.max_body_bytes));
    }
    if (ec == beast::error::timeout)  // headers started, never finished
      co_return refused(headers_late(settings));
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
      admission.refusal = too_large(settings, announced, admission.body_limit);
    const std::string encoding = request.header("content-encoding");
    if (!admission.refusal && has_body && !encoding.empty() && encoding != "identity" &&
        encoding != "gzip" && encoding != "x-gzip")
      admission.refusal = problem(
          415, "Unsupported Media Type",
          "Content-Encoding '" + encoding.substr(0, 100) + "' is not supported (gzip or identity)");
    if (!admission.refusal && has_body && !(chunked ? share.cover(0) : share.hold(announced)))
      admission.refusal = no_room(budget);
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
        co_return refused(body_late(settings));
      case BodyEnd::slow:
        co_return refused(body_slow(settings, request.body.size(), elapsed_ms(t0) / 1000));
      case BodyEnd::too_large:
        co_return refused(problem(413, "Payload Too Large",
                                  "the body exceeds " + std::to_string(admission.body_limit) +
                                      " bytes, the most this resource accepts"));
      case BodyEnd::no_room:
        co_return refused(no_room(budget));
      case BodyEnd::malformed:
        co_return refused(problem(400, "Bad Request", "malformed chunked body"));
    }
    co_return Outcome{};
  }

  // The handler's answer, on the admitted lane's thread, the body decoded first.
  Response answer(Request& request, const Admission& admission, BodyShare& share) {
    if (auto refusal = decode_body(request, admission.body_limit, share))
      return std::move(*refusal);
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
    : impl_(std::make_unique<Impl>(std::move(settings), std::move(admit), std::move(handler),
                                   std::move(log), std::move(note))) {}

HttpServer::~HttpServer() = default;

void HttpServer::start() {
  auto& im = *impl_;
  im.listener.start(im.settings.host, im.settings.port,
                    [&im](tcp::socket socket) { return im.serve(std::move(socket)); });
}

unsigned short HttpServer::port() const {
  return impl_->listener.port();
}

void HttpServer::run() {
  auto& im = *impl_;
  im.listener.run(im.settings.threads);
  im.quick.join();  // every connection has drained: the lanes have nothing left to run
  im.heavy.join();
}

void HttpServer::stop() {
  impl_->listener.stop();
}

}  // namespace traverse::server
