#pragma once
// The HTTP front (Boost.Beast, kept inside http/server.cpp): one coroutine per connection,
// keep-alive, a header and a body timeout. What a request may cost is settled on its headers,
// before its body is read: who asks (Admit), how large a body its route takes, and whether the
// bodies already in flight leave room for it. The I/O threads only read and write: admission
// with a body, decoding and every handler run in the worker lanes.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "server/http/http.hpp"

namespace traverse::server {

struct HttpSettings {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;                   // 0: an ephemeral port (see HttpServer::port)
  std::uint64_t max_body_bytes = 256ull << 20;  // no route takes more (its own limit may be less)
  // Bodies being received or decoded, all connections together: beyond, 503 with Retry-After.
  std::uint64_t body_memory_bytes = 512ull << 20;
  double header_timeout_s = 15;  // a client that does not finish its headers in time
  double body_timeout_s = 120;   // … or pauses this long within its body (a stalled upload)
  // … or sends it slower than this on average once body_timeout_s have passed: 4 kB/s is
  // about a GPRS uplink, the slowest link a field device uploads over; a byte every few seconds
  // is an attack on the body budget, not a client.
  double min_body_bytes_per_s = 4096;
  double idle_timeout_s = 30;  // keep-alive connection with no new request
  // Open connections at most (each may hold a 64 kB header buffer): past it, 503 and close.
  int max_connections = 4096;
  int threads = 2;        // I/O threads: they accept, read and write, and wait for nothing
  int quick_threads = 2;  // the quick lane: health, metrics, static files, admission
  int heavy_threads = 4;  // the heavy lane: queries, uploads, everything else
};

// Which worker threads answer a request. The quick lane is never behind a slow query, so
// /healthz answers while every heavy thread is busy.
enum class Lane { quick, heavy };

// What a request may cost, decided from its headers (the body is not read yet).
struct Admission {
  std::optional<Response> refusal;  // answered as it is, the body never read (401, 403, 413…)
  std::uint64_t body_limit = 0;     // the largest body its route takes, after decoding
  Lane lane = Lane::heavy;
};
// `has_body`: the request announces a body. Then the callback authorizes (it may read the
// store) and runs in the quick lane; without one it only classifies and runs on the I/O thread.
// It may set Request::route (the metrics label of a refusal).
using Admit = std::function<Admission(Request& head, bool has_body)>;
using Handler = std::function<Response(Request&)>;
// Called once per request after the response was written: for the log and the metrics.
using RequestLog = std::function<void(const Request&, int status, std::size_t bytes, double ms)>;
// What the server has to say about itself (it cannot accept connections, and when it can again).
using ServerLog = std::function<void(const std::string&)>;

class HttpServer {
 public:
  HttpServer(HttpSettings settings, Admit admit, Handler handler, RequestLog log,
             ServerLog note = {});
  ~HttpServer();
  // Binds (throws std::runtime_error naming the address on failure).
  void start();
  unsigned short port() const;
  // Blocks until stop(): serves with settings.threads threads.
  void run();
  // Stops accepting; connections finish the request they are in, then close.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace traverse::server
