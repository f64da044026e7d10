#include "server/http/listener.hpp"

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <chrono>
#include <exception>
#include <stdexcept>
#include <thread>
#include <vector>

#include "server/http/limits.hpp"

namespace traverse::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

Listener::Listener(int max_connections, ServerLog note)
    : max_connections_(max_connections), note_(std::move(note)) {}

void Listener::start(const std::string& host, unsigned short port, Serve serve) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) throw std::runtime_error("--listen: '" + host + "' is not an IP address");
  const tcp::endpoint ep(address, port);
  acceptor_.open(ep.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(ep, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(port) + ": " +
                             ec.message());
  asio::co_spawn(accept_strand_, accept_loop(std::move(serve)), asio::detached);
}

unsigned short Listener::port() const {
  return acceptor_.local_endpoint().port();
}

void Listener::run(int threads) {
  auto guard = asio::make_work_guard(io_);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back([&] { io_.run(); });
  // The guard keeps run() going until stop() releases it and the connections have drained.
  asio::steady_timer drain(io_);
  std::function<void()> watch = [&] {
    drain.expires_after(std::chrono::milliseconds(50));
    drain.async_wait([&](boost::system::error_code) {
      if (stopping_ && connections_ == 0) {
        guard.reset();
        io_.stop();
        return;
      }
      watch();
    });
  };
  watch();
  io_.run();
  for (auto& t : pool) t.join();
}

void Listener::stop() {
  asio::post(accept_strand_, [this] {
    boost::system::error_code ec;
    acceptor_.close(ec);
    std::lock_guard lock(idle_mu_);
    stopping_ = true;
    for (auto& [id, cancel] : idle_) cancel();
    idle_.clear();
  });
}

long Listener::enrol() {
  std::lock_guard lock(idle_mu_);
  return next_connection_++;
}

void Listener::idle(long id, std::function<void()> cancel) {
  std::lock_guard lock(idle_mu_);
  if (!stopping_)
    idle_.emplace(id, std::move(cancel));
  else
    idle_.erase(id);
}

void Listener::busy(long id) {
  std::lock_guard lock(idle_mu_);
  idle_.erase(id);
}

// Every connection holds a buffer of up to the header limit: past max_connections a new one
// is told 503 in one non-blocking write and closed, and the ones already open go on.
void Listener::turn_away(tcp::socket& socket) {
  boost::system::error_code ec;
  socket.non_blocking(true, ec);
  if (!ec) socket.write_some(asio::buffer(connection_limit_answer()), ec);
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
  if (!full_ && note_)
    note_("at the connection limit (" + std::to_string(max_connections_) +
          ", --max-connections): new connections are answered 503 until some close");
  full_ = true;
}

asio::awaitable<void> Listener::accept_loop(Serve serve) {
  bool failing = false;
  for (;;) {
    boost::system::error_code ec;
    // Each connection on its own strand, so stop() can cancel it from another thread.
    tcp::socket socket = co_await acceptor_.async_accept(
        asio::make_strand(io_), asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      if (stopping_ || ec == asio::error::operation_aborted) co_return;
      // E.g. out of file descriptors: the connection stays in the backlog, so accepting again
      // at once would spin. Keep serving the others, try again shortly, say so once.
      if (!failing && note_)
        note_("cannot accept connections: " + ec.message() + " (" +
              std::to_string(connections_.load()) + " open); trying again every 100 ms");
      failing = true;
      asio::steady_timer pause(accept_strand_, std::chrono::milliseconds(100));
      co_await pause.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      continue;
    }
    if (failing && note_) note_("accepting connections again");
    failing = false;
    if (connections_.load() >= max_connections_) {
      turn_away(socket);
      continue;
    }
    if (full_ && note_) note_("below the connection limit again");
    full_ = false;
    ++connections_;
    auto executor = socket.get_executor();
    asio::co_spawn(executor, serve(std::move(socket)), [this](std::exception_ptr failed) {
      if (!failed || !note_) return;
      try {
        std::rethrow_exception(failed);
      } catch (const std::exception& e) {
        note_(std::string("a connection failed: ") + e.what());
      }
    });
  }
}

}  // namespace traverse::server
