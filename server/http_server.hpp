#pragma once
// The HTTP front (Boost.Beast, kept inside http_server.cpp): one coroutine per connection,
// keep-alive, a header and a body timeout, and the upload limit checked on the header so that
// an oversized body is refused (413) without being read.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "server/http.hpp"

namespace traverse::server {

struct HttpSettings {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;  // 0: an ephemeral port (see HttpServer::port)
  std::uint64_t max_body_bytes = 256ull << 20;
  double header_timeout_s = 15;  // a client that does not finish its headers in time
  double body_timeout_s = 120;   // … or pauses this long within its body (a stalled upload)
  double idle_timeout_s = 30;    // keep-alive connection with no new request
  int threads = 2;
};

using Handler = std::function<Response(Request&)>;
// Called once per request after the response was written: for the log and the metrics.
using RequestLog = std::function<void(const Request&, int status, std::size_t bytes, double ms)>;
// What the server has to say about itself (it cannot accept connections, and when it can again).
using ServerLog = std::function<void(const std::string&)>;

class HttpServer {
 public:
  HttpServer(HttpSettings settings, Handler handler, RequestLog log, ServerLog note = {});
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
