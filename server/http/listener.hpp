#pragma once
// The listening side of the HTTP front (server.hpp): the I/O context, the acceptor and the
// connections' bookkeeping. Accepts on a strand of its own and gives each connection a strand
// of its own (so that stop() can cancel it from another thread); past the connection limit, a
// new connection is told 503 and closed while the open ones go on; on stop(), the acceptor
// closes and the connections idle between requests are cancelled. Asio only: what a connection
// says is server.cpp's, the one file that compiles Beast.
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>  // before Asio's awaitable.hpp, which uses std::exchange without it

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>

#include "server/http/server.hpp"

namespace traverse::server {

class Listener {
 public:
  // The coroutine that serves one accepted connection, on the connection's strand. It calls
  // closed() when it is done.
  using Serve = std::function<boost::asio::awaitable<void>(boost::asio::ip::tcp::socket)>;

  Listener(int max_connections, ServerLog note);
  // Binds and starts accepting (throws std::runtime_error naming the address on failure).
  void start(const std::string& host, unsigned short port, Serve serve);
  unsigned short port() const;
  // Blocks, with `threads` threads, until stop() was called and every connection has closed.
  void run(int threads);
  // Stops accepting; connections finish the request they are in, then close.
  void stop();

  bool stopping() const { return stopping_; }
  // A connection's number, for idle() and busy().
  long enrol();
  // The connection waits for its next request: stop() cancels it with `cancel`.
  void idle(long id, std::function<void()> cancel);
  void busy(long id);
  // A connection counted when it was accepted has closed.
  void closed() { --connections_; }

 private:
  boost::asio::awaitable<void> accept_loop(Serve serve);
  void turn_away(boost::asio::ip::tcp::socket& socket);

  const int max_connections_;
  const ServerLog note_;
  boost::asio::io_context io_;
  boost::asio::strand<boost::asio::io_context::executor_type> accept_strand_ =
      boost::asio::make_strand(io_);
  boost::asio::ip::tcp::acceptor acceptor_{accept_strand_};
  std::atomic<bool> stopping_{false};
  std::atomic<int> connections_{0};
  bool full_ = false;  // at the connection limit (accept strand only)
  // Connections waiting for their next request: cancelled at once on stop().
  std::mutex idle_mu_;
  std::map<long, std::function<void()>> idle_;
  long next_connection_ = 0;
};

}  // namespace traverse::server
