// Boost.Beast lives here and nowhere else.
#include "server/http_server.hpp"

#include <zlib.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/redirect_error.hpp>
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

// Inflates a gzip body; false when it is not gzip or exceeds the limit (then `too_large`).
bool gunzip(const std::string& in, std::uint64_t limit, std::string& out, bool& too_large) {
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) return false;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  out.clear();
  char chunk[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    zs.next_out = reinterpret_cast<Bytef*>(chunk);
    zs.avail_out = sizeof chunk;
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) break;
    out.append(chunk, sizeof chunk - zs.avail_out);
    if (out.size() > limit) {
      too_large = true;
      break;
    }
    if (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0) break;  // truncated
  }
  inflateEnd(&zs);
  return rc == Z_STREAM_END && !too_large;
}

Request to_request(const http::request_header<>& req, std::string body, const std::string& remote) {
  Request r;
  r.method = std::string(req.method_string());
  r.target = std::string(req.target());
  const auto q = r.target.find('?');
  r.path = url_decode(std::string_view(r.target).substr(0, q), false);
  if (q != std::string::npos) r.query = parse_query(std::string_view(r.target).substr(q + 1));
  for (const auto& f : req) {
    std::string name(f.name_string());
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    auto [it, fresh] = r.headers.emplace(name, std::string(f.value()));
    if (!fresh) it->second += ", " + std::string(f.value());
  }
  r.body = std::move(body);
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

  void set_idle(long id, const std::shared_ptr<beast::tcp_stream>& s, bool on) {
    std::lock_guard lock(idle_mu);
    if (on && !stopping)
      idle.emplace(id, s);
    else
      idle.erase(id);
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
      auto executor = socket.get_executor();
      asio::co_spawn(executor, serve(std::move(socket)), asio::detached);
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
        more = resp.stream(part);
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

  Response body_late() const {
    return problem(408, "Request Timeout",
                   "the body paused for more than " + seconds(settings.body_timeout_s) + " s");
  }

  Response too_large(std::uint64_t announced) const {
    return problem(413, "Payload Too Large",
                   "the body is " + std::to_string(announced) +
                       " bytes; this server accepts at most " +
                       std::to_string(settings.max_body_bytes) + " (--max-upload-mb)");
  }

  asio::awaitable<void> serve(tcp::socket socket) {
    ++connections;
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
      boost::system::error_code ec;
      http::request_parser<http::empty_body> head;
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
      const auto t0 = Clock::now();
      if (ec == http::error::body_limit) {  // the announced Content-Length is too large
        Request r;
        r.method = std::string(head.get().method_string());
        r.target = std::string(head.get().target());
        r.remote = remote;
        // The parser stops before the header is done, so its content_length() may not be asked
        // (Beast asserts); the field itself is there and was validated as it was read.
        co_await refuse(stream, r, too_large(announced_length(head.get())), 11, t0);
        break;
      }
      if (ec == beast::error::timeout && buffer.size() > 0) {  // headers started, never finished
        Request r;
        r.method = "?";
        r.target = "?";
        r.remote = remote;
        co_await refuse(stream, r,
                        problem(408, "Request Timeout",
                                "the request headers did not arrive within " +
                                    seconds(settings.header_timeout_s) + " s"),
                        11, t0);
        break;
      }
      if (ec) {
        if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
            ec == asio::error::operation_aborted || ec == asio::error::connection_reset ||
            ec == asio::error::eof)
          break;
        Request r;
        r.method = "?";
        r.target = "?";
        r.remote = remote;
        co_await refuse(stream, r,
                        problem(400, "Bad Request", "malformed HTTP request: " + ec.message()), 11,
                        t0);
        break;
      }
      const unsigned version = head.get().version();
      Request r;
      r.method = std::string(head.get().method_string());
      r.target = std::string(head.get().target());
      r.remote = remote;
      if (head.content_length() && *head.content_length() > settings.max_body_bytes) {
        co_await refuse(stream, r, too_large(*head.content_length()), version, t0);
        break;
      }
      // A client that waits for "100 Continue" before its body (curl does for large bodies)
      // gets it now: the headers passed the size check.
      if (beast::iequals(head.get()[http::field::expect], "100-continue")) {
        http::response<http::empty_body> go{http::status::continue_, version};
        stream.expires_after(ms(settings.body_timeout_s));
        co_await http::async_write(stream, go, asio::redirect_error(asio::use_awaitable, ec));
        if (ec) break;
      }
      std::string body;
      std::optional<http::request_header<>> head_store;  // when the parser took the header
      bool keep_alive_req = head.keep_alive();
      if (head.content_length() && !head.chunked()) {
        // A body of known length goes straight from the socket into one string: far faster
        // than the parser's 64 KB steps for uploads of tens of megabytes.
        const auto n = static_cast<std::size_t>(*head.content_length());
        body.resize(n);
        const std::size_t have = std::min(buffer.size(), n);
        std::memcpy(body.data(), buffer.data().data(), have);
        buffer.consume(have);
        // The timeout is on each pause, not on the whole body (as nginx's client_body_timeout):
        // a large upload over a slow link may take long, a stalled one may not.
        for (std::size_t got = have; got < n && !ec;) {
          deadline.arm(settings.body_timeout_s);
          got += co_await stream.async_read_some(asio::buffer(body.data() + got, n - got),
                                                 asio::redirect_error(asio::use_awaitable, ec));
        }
        deadline.disarm();
        deadline.classify(ec);
        if (ec == beast::error::timeout) {
          co_await refuse(stream, r, body_late(), version, t0);
          break;
        }
        if (ec) {  // the client went away mid-body: nothing to answer, nothing stored
          if (log) log(r, 400, 0, 0);
          break;
        }
      } else {
        http::request_parser<http::string_body> parser(std::move(head));
        parser.body_limit(settings.max_body_bytes);
        while (!ec && !parser.is_done()) {
          deadline.arm(settings.body_timeout_s);
          co_await http::async_read_some(stream, buffer, parser,
                                         asio::redirect_error(asio::use_awaitable, ec));
        }
        deadline.disarm();
        deadline.classify(ec);
        if (ec) {
          if (ec == http::error::body_limit) {
            co_await refuse(stream, r,
                            problem(413, "Payload Too Large",
                                    "the body exceeds " + std::to_string(settings.max_body_bytes) +
                                        " bytes (--max-upload-mb)"),
                            version, t0);
          } else if (ec == beast::error::timeout) {
            co_await refuse(stream, r, body_late(), version, t0);
          } else if (ec == http::error::partial_message || ec == http::error::end_of_stream) {
            if (log) log(r, 400, 0, 0);
          } else {
            co_await refuse(stream, r,
                            problem(400, "Bad Request", "malformed HTTP body: " + ec.message()),
                            version, t0);
          }
          break;
        }
        keep_alive_req = parser.get().keep_alive();
        body = std::move(parser.get().body());
        head_store.emplace(std::move(parser.get().base()));
      }
      const bool keep_alive = keep_alive_req && !stopping;
      Request request = to_request(head_store ? *head_store : head.get(), std::move(body), remote);
      request.body_ms = elapsed_ms(t0);
      Response resp;
      const std::string encoding = request.header("content-encoding");
      bool handled = false;
      if (!encoding.empty() && encoding != "identity") {
        if (encoding != "gzip" && encoding != "x-gzip") {
          resp = problem(415, "Unsupported Media Type",
                         "Content-Encoding '" + encoding + "' is not supported (gzip or identity)");
          handled = true;
        } else {
          std::string plain;
          bool too_large = false;
          if (!gunzip(request.body, settings.max_body_bytes, plain, too_large)) {
            resp = too_large ? problem(413, "Payload Too Large",
                                       "the gzip body inflates beyond " +
                                           std::to_string(settings.max_body_bytes) + " bytes")
                             : problem(400, "Bad Request",
                                       "Content-Encoding: gzip, but the body is not a complete "
                                       "gzip stream");
            handled = true;
          } else {
            request.body = std::move(plain);
            request.headers.erase("content-encoding");
          }
        }
      }
      if (!handled) {
        try {
          resp = handler(request);
        } catch (const std::exception& e) {
          resp = problem(500, "Internal Server Error", e.what());
        }
      }
      if (resp.stream) {
        if (!co_await write_streamed(stream, request, resp, version, keep_alive, t0)) break;
        if (!keep_alive || version < 11) break;
        continue;
      }
      const std::size_t bytes = resp.body_size();
      // Logged (and counted) before the write, so that a client's next request already sees it.
      if (log) log(request, resp.status, bytes, elapsed_ms(t0));
      stream.expires_after(ms(settings.body_timeout_s));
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
      if (ec || !keep_alive) break;
    }
    set_idle(id, shared, false);
    boost::system::error_code ignored;
    stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
    --connections;
  }
};

HttpServer::HttpServer(HttpSettings settings, Handler handler, RequestLog log, ServerLog note)
    : impl_(std::make_unique<Impl>()) {
  impl_->settings = std::move(settings);
  impl_->handler = std::move(handler);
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
